// SPDX-License-Identifier: MIT
#pragma once
/// @file A run decomposed over MPI ranks (built with FLOE_MPI): the communicator systems reduce
/// through, and the Decomposition resource the parallel systems (systems/parallel/) read and
/// write: the slabs, the particle exchange and the halo's width.
///
/// SlabDistribution is the engine::Distribution a run on several ranks is loaded with: it makes
/// the resource before the step graph is built and, once every system has set up on the whole
/// scene, balances the slabs and keeps each rank's own particles (ParticleExchange::keep_own_slab).
/// The first neighbour rebuild then builds the halo (systems/parallel/migrate).
#include "engine/parallel/communicator.hpp"
#include "engine/parallel/particle_exchange.hpp"

#include <mpi.h>

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace engine::parallel {

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm);
  int ranks() const override { return ranks_; }
  int rank() const override { return rank_; }
  void sum(std::span<double> values) const override;
  void max(std::span<double> values) const override;
  std::vector<double> gather(std::span<const double> mine) const override;
  MPI_Comm comm() const { return comm_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
};

struct Decomposition {
  static constexpr std::string_view kName = "decomposition";
  MPI_Comm comm = MPI_COMM_NULL;
  std::optional<SlabDecomposition> slabs;
  std::optional<ParticleExchange> exchange;
  std::vector<double> weights;  ///< balance weight of a particle of each kind (empty: 1 each)
  long rebuilds = 0;            ///< halo builds so far
  /// Checkpointed (each rank its own): the cuts, the rebuild count (the balance cadence) and the
  /// halo's bookkeeping, so a resumed run refreshes the ghosts the checkpoint holds.
  void save(StateSection& out) const;
  void load(const StateSection& in);
};

class SlabDistribution final : public Distribution {
 public:
  /// Slabs along `axis` of [lo, hi) (the scene's domain), balanced by `weights` per kind.
  SlabDistribution(MPI_Comm comm, int axis, std::vector<double> weights);
  const Communicator& communicator() const override { return comm_; }
  void prepare(ResourceStore& resources) override;
  void start(ParticleStore& store, ResourceStore& resources, const SceneInfo& scene) override;
  int axis() const { return axis_; }

 private:
  MpiCommunicator comm_;
  int axis_ = 0;
  std::vector<double> weights_;
};

}  // namespace engine::parallel
