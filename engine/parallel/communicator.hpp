// SPDX-License-Identifier: MIT
#pragma once
/// @file What a system may ask of the other processes of a domain-decomposed run: reductions.
///
/// A run on one process (every serial build, and the MPI build on one rank) has the serial
/// communicator, whose reductions return their argument: the systems call the same code either
/// way and the single-process digits do not change. The MPI build supplies an MPI one
/// (engine/parallel/mpi_communicator.hpp). Systems reach it through StepContext (all_sum,
/// all_max, ...), which times each call as that system's communication wait.
///
/// Every rank must make the same reductions in the same order, or the run deadlocks. The step
/// graph runs independent systems concurrently, in an order that may differ between ranks, so
/// a system that communicates declares the ordering token Communication (write): the graph then
/// chains all such systems in one order, the same on every rank (see declare_communication).
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int ranks() const { return 1; }
  virtual int rank() const { return 0; }
  /// In place: each value becomes its sum over the ranks.
  virtual void sum(std::span<double> /*values*/) const {}
  /// In place: each value becomes its largest value over the ranks.
  virtual void max(std::span<double> /*values*/) const {}
  /// Every rank's `mine`, concatenated in rank order (the same vector on every rank), for
  /// reductions that must give the same bits everywhere whatever MPI's own summation order:
  /// each rank then combines the pieces in rank order itself.
  virtual std::vector<double> gather(std::span<const double> mine) const;  // one process: `mine`
};

/// Every rank's text, or nothing, in rank order (the same on every rank): collective.
std::vector<std::optional<std::string>> gather_texts(const Communicator& comm, const std::optional<std::string>& mine);

struct RankFailure {
  int rank = 0;
  std::string message;
};
/// A failure one rank met where the others may have met none (a checkpoint file of its own that
/// cannot be written or read): collective. Each rank passes its message, or nothing; every rank
/// gets the lowest failing rank and its message (the same on every rank), so all of them stop
/// together instead of the others waiting for it in the next collective.
std::optional<RankFailure> first_failure(const Communicator& comm, const std::optional<std::string>& mine);

class ParticleStore;
class ResourceStore;
struct SceneInfo;

/// How a run is spread over processes (the MPI build's slabs: engine/parallel/decomposition.hpp).
/// A Simulation loaded with one calls prepare() before its step graph is built and start() once
/// every system's setup() has run on the whole scene, which every rank built alike.
class Distribution {
 public:
  virtual ~Distribution() = default;
  virtual const Communicator& communicator() const = 0;
  /// Adds the resources the parallel systems read and write.
  virtual void prepare(ResourceStore& resources) = 0;
  /// Keeps this rank's share of the particles.
  virtual void start(ParticleStore& store, ResourceStore& resources, const SceneInfo& scene) = 0;
};

/// The communicator of a run on one process.
const Communicator& serial_communicator();

/// Ordering token of systems that communicate (reductions, halo messages): a write of it puts
/// every such system on one chain of the step graph, in the same order on every rank.
struct Communication {
  static constexpr std::string_view kName = "communication";
};

}  // namespace engine
