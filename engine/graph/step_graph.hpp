// SPDX-License-Identifier: MIT
#pragma once
/// @file The step graph: a oneTBB flow graph of continue_nodes derived from access declarations.
///
/// Edges follow the classic hazards between systems in execution-priority order (phase, then
/// scene order): read-after-write, write-after-read and write-after-write on any component or
/// resource. The graph is reduced transitively (an edge implied by a longer path is dropped),
/// built once per scene and re-triggered every step; continue_nodes re-arm themselves.
///
/// A system that writes `Structural` (it reorders particles) is a barrier: it comes after every
/// system before it and before every system after it.
#include "engine/profile/profiler.hpp"
#include "engine/system/system.hpp"

#include <oneapi/tbb/flow_graph.h>

#include <memory>
#include <string>
#include <vector>

namespace engine {

struct GraphEdge {
  int from = 0, to = 0;
  std::vector<std::string> resources;  ///< what causes the hazard
};

/// Derives the hazard edges of systems given in execution-priority order, then drops every edge
/// that a longer path already implies. Pure function, tested on its own.
std::vector<GraphEdge> derive_edges(const std::vector<AccessList>& access);

class StepGraph {
 public:
  struct Node {
    System* system = nullptr;
    StepContext* context = nullptr;
    int profile_slot = -1;
  };
  /// `nodes` must already be in execution-priority order.
  StepGraph(std::vector<Node> nodes, Profiler* profiler);
  StepGraph(const StepGraph&) = delete;
  StepGraph& operator=(const StepGraph&) = delete;

  /// Runs every system once, respecting the edges; rethrows the first exception of a system.
  void run();
  /// Runs the systems one after the other in priority order on the calling thread: for a graph
  /// that is a pure chain (dem/subcycle's) it saves the flow graph's wake-up per run.
  void run_serial();

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  /// Length of the longest chain of dependent systems (1 for independent systems).
  int critical_path_length() const;
  std::string dot(const std::string& title) const;
  std::string text() const;

 private:
  void execute(std::size_t i);
  std::vector<Node> nodes_;
  std::vector<GraphEdge> edges_;
  Profiler* profiler_;
  oneapi::tbb::flow::graph graph_;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> tbb_nodes_;
};

}  // namespace engine
