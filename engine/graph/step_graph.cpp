// SPDX-License-Identifier: MIT
#include "engine/graph/step_graph.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>
#include <set>

namespace engine {

namespace flow = oneapi::tbb::flow;

std::vector<GraphEdge> derive_edges(const std::vector<AccessList>& access) {
  const int n = static_cast<int>(access.size());
  std::map<std::pair<int, int>, std::set<std::string>> hazards;
  struct State {
    int last_writer = -1;
    std::vector<int> readers;
  };
  std::map<std::string, State> state;
  // A structural change (reordering particles) is a barrier: after everything before it and
  // before everything after it, whatever they touch.
  std::vector<int> barriers;
  for (int s = 0; s < n; ++s) {
    const Access* st = access[as_size(s)].find(Structural::kName);
    if (st && st->write) barriers.push_back(s);
  }
  for (int b : barriers)
    for (int s = 0; s < n; ++s)
      if (s != b) hazards[{std::min(s, b), std::max(s, b)}].insert(std::string(Structural::kName));
  for (int s = 0; s < n; ++s) {
    for (const auto& a : access[as_size(s)].items()) {
      if (a.name == Structural::kName) continue;
      auto& st = state[a.name];
      if (!a.write) {
        if (st.last_writer >= 0) hazards[{st.last_writer, s}].insert(a.name);
        st.readers.push_back(s);
      } else {
        if (st.last_writer >= 0) hazards[{st.last_writer, s}].insert(a.name);
        for (int r : st.readers)
          if (r != s) hazards[{r, s}].insert(a.name);
        st.last_writer = s;
        st.readers.clear();
      }
    }
  }
  // Transitive reduction: drop u->v if v is reachable from u through another successor.
  std::vector<std::vector<int>> succ(as_size(n));
  for (const auto& [e, r] : hazards) succ[as_size(e.first)].push_back(e.second);
  auto reachable_without = [&](int u, int v) {
    std::vector<char> seen(as_size(n), 0);
    std::vector<int> stack;
    for (int w : succ[as_size(u)])
      if (w != v) stack.push_back(w);
    while (!stack.empty()) {
      const int w = stack.back();
      stack.pop_back();
      if (w == v) return true;
      if (seen[as_size(w)]) continue;
      seen[as_size(w)] = 1;
      for (int x : succ[as_size(w)]) stack.push_back(x);
    }
    return false;
  };
  std::vector<GraphEdge> edges;
  for (const auto& [e, r] : hazards)
    if (!reachable_without(e.first, e.second))
      edges.push_back({e.first, e.second, std::vector<std::string>(r.begin(), r.end())});
  return edges;
}

StepGraph::StepGraph(std::vector<Node> nodes, Profiler* profiler) : nodes_(std::move(nodes)), profiler_(profiler) {
  std::vector<AccessList> access;
  for (const auto& nd : nodes_) access.push_back(nd.context->access());
  edges_ = derive_edges(access);

  start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(graph_);
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    tbb_nodes_.push_back(std::make_unique<flow::continue_node<flow::continue_msg>>(
        graph_, [this, i](const flow::continue_msg&) { execute(i); }));
  std::vector<int> in_degree(nodes_.size(), 0);
  for (const auto& e : edges_) {
    flow::make_edge(*tbb_nodes_[as_size(e.from)], *tbb_nodes_[as_size(e.to)]);
    ++in_degree[as_size(e.to)];
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (in_degree[i] == 0) flow::make_edge(*start_, *tbb_nodes_[i]);
}

void StepGraph::execute(std::size_t i) {
  auto& nd = nodes_[i];
  const auto t0 = Profiler::clock::now();
  nd.system->run(*nd.context);
  if (profiler_ && nd.profile_slot >= 0) profiler_->record(nd.profile_slot, t0, Profiler::clock::now());
}

void StepGraph::run() {
  if (nodes_.empty()) return;
  start_->try_put(flow::continue_msg{});
  try {
    graph_.wait_for_all();
  } catch (...) {
    graph_.reset();  // re-arm the nodes so the graph stays usable after a failure
    throw;
  }
}

void StepGraph::run_serial() {
  for (std::size_t i = 0; i < nodes_.size(); ++i) execute(i);
}

int StepGraph::critical_path_length() const {
  std::vector<int> depth(nodes_.size(), 1);
  // Edges go from lower to higher index (priority order), so one forward sweep suffices.
  for (std::size_t v = 0; v < nodes_.size(); ++v)
    for (const auto& e : edges_)
      if (e.to == static_cast<int>(v))
        depth[v] = std::max(depth[v], depth[as_size(e.from)] + 1);
  return nodes_.empty() ? 0 : *std::max_element(depth.begin(), depth.end());
}

std::string StepGraph::dot(const std::string& title) const {
  std::string s = fmt::format("digraph \"{}\" {{\n  rankdir=LR;\n  node [shape=box, fontname=\"monospace\"];\n", title);
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    s += fmt::format("  n{} [label=\"{}\\n({})\"];\n", i, nodes_[i].system->name(), to_string(nodes_[i].system->phase()));
  for (const auto& e : edges_) s += fmt::format("  n{} -> n{} [label=\"{}\"];\n", e.from, e.to, fmt::join(e.resources, ","));
  s += "}\n";
  return s;
}

std::string StepGraph::text() const {
  std::string s;
  std::vector<std::vector<std::string>> after_of(nodes_.size());  // one pass over the edges, not one per node
  for (const auto& e : edges_)
    after_of[as_size(e.to)].push_back(
        fmt::format("{} ({})", nodes_[as_size(e.from)].system->name(), fmt::join(e.resources, ",")));
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const auto& after = after_of[i];
    s += fmt::format("  {:2d}. {:<26} [{}]{}{}\n", i + 1, nodes_[i].system->name(), to_string(nodes_[i].system->phase()),
                     after.empty() ? "" : "  after ", fmt::join(after, "; "));
  }
  return s;
}

}  // namespace engine
