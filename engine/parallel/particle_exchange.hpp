// SPDX-License-Identifier: MIT
#pragma once
/// @file Domain decomposition of the particle store over MPI processes (built with FLOE_MPI).
///
/// Each process (rank) owns the particles of one slab of the domain along one axis and holds,
/// after its own particles, ghost copies of the other ranks' particles within a halo width of
/// its slab (the neighbour list's reach, r_e + skin), so that the neighbour list and every operator see
/// whole neighbourhoods. Three operations keep that true as the flow moves:
///  - migrate(): ghosts are dropped and every owned particle that left the slab is sent, with
///    all its columns, to the rank whose slab now holds it (at a neighbour rebuild);
///  - build_halo(): each rank sends the owned particles within the width of another rank's slab
///    to that rank, which appends them to its kind ranges as ghosts, and both remember who sent
///    what;
///  - refresh(): the same particles' current values of some columns are sent again (after an
///    operator wrote a column that a later operator reads at neighbours: pressure after the PPE,
///    positions after the prediction), point to point between the ranks that share a halo.
/// SlabDecomposition::balance() moves the cuts so that each rank holds about the same weight of
/// particles (a dam break carries its water to one end: fixed slabs would leave ranks idle).
///
/// The layer knows only the store's columns, positions and kinds, not what the particles are:
/// which columns to refresh and when is the systems' business. Columns travel as raw bytes in the
/// order of their names, so every rank must declare the same columns (checked on first use).
/// The design follows LAMMPS's "comm" (borders, forward communication, exchange) with slabs in
/// place of its 3D brick of processes.
#include "engine/core/types.hpp"
#include "engine/store/particle_store.hpp"
#include "engine/store/state.hpp"

#include <mpi.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace engine::parallel {

/// Rank r owns the positions with cut(r) <= x[axis] < cut(r + 1); the first and last slabs
/// reach to infinity, so every position has an owner.
class SlabDecomposition {
 public:
  /// Equal slabs of [lo, hi) along `axis` (0, 1, 2) for `ranks` ranks.
  SlabDecomposition(int ranks, int axis, double lo, double hi);
  int ranks() const { return static_cast<int>(cuts_.size()) - 1; }
  int axis() const { return axis_; }
  /// The rank whose slab holds x.
  int rank_of(const Vec3& x) const;
  /// Distance along the axis from x to rank r's slab (0 inside it).
  double distance_to(const Vec3& x, int r) const;
  /// Interior cut positions: cut(r) for r = 1 .. ranks - 1 (cut(0) = -inf, cut(ranks) = +inf).
  double cut(int r) const { return cuts_.at(static_cast<std::size_t>(r)); }
  /// Moves the cuts so that each slab holds 1/ranks of the total weight of the owned particles
  /// of all ranks (collective): weight[k] per particle of kind k (an empty list weighs every
  /// particle 1). A histogram of `bins` bins over [lo, hi) is summed over the ranks, so a slab
  /// is balanced to within the weight of one bin.
  void balance(MPI_Comm comm, const ParticleStore& store, std::span<const double> weight = {}, int bins = 4096);
  /// The cuts, for a checkpoint (cut(0) .. cut(ranks)); restore_cuts() throws CheckpointError if
  /// they are not ranks + 1 increasing values.
  const std::vector<double>& cuts() const { return cuts_; }
  void restore_cuts(const std::vector<double>& cuts);

 private:
  int axis_ = 0;
  double lo_ = 0.0, hi_ = 1.0;
  std::vector<double> cuts_;  // ranks + 1 entries, cuts_[0] = -inf, cuts_[ranks] = +inf
};

/// What the last migrate() / build_halo() moved on this rank.
struct ExchangeStats {
  Index migrated_out = 0, migrated_in = 0;  ///< owned particles sent and received by migrate()
  Index ghosts_out = 0, ghosts_in = 0;      ///< halo particles sent and received by build_halo()
  int halo_neighbours = 0;                  ///< ranks this rank exchanges ghosts with
  std::size_t record_bytes = 0;             ///< bytes of one particle with all its columns
};

class ParticleExchange {
 public:
  explicit ParticleExchange(MPI_Comm comm);
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }

  /// Start of a run: every rank built the same whole scene; each keeps the owned particles of
  /// its own slab and drops the rest (no messages).
  void keep_own_slab(ParticleStore& store, const SlabDecomposition& slabs);
  /// Drops the ghosts, then sends every owned particle outside this rank's slab to its owner
  /// (collective). Owned particles keep their order; those received follow them, kind by kind.
  void migrate(ParticleStore& store, const SlabDecomposition& slabs);
  /// Appends to each kind range, as ghosts, the other ranks' owned particles within `width` of
  /// this rank's slab, all columns (collective). The store must hold no ghosts (call migrate()
  /// first). Until the next build_halo() the owned particles must not be reordered: refresh()
  /// sends the same indices again.
  void build_halo(ParticleStore& store, const SlabDecomposition& slabs, double width);
  /// Sends the current values of `columns` of the particles build_halo() sent, to their ghost
  /// copies (collective among the ranks that share a halo).
  void refresh(ParticleStore& store, std::span<const std::string> columns);

  const ExchangeStats& stats() const { return stats_; }
  /// The halo bookkeeping of the last build_halo() (who sent what, where the ghosts are), for a
  /// checkpoint: a run resumed between two rebuilds refreshes the same ghosts as the one that
  /// went on. load() throws CheckpointError if it was written with another number of ranks.
  void save(StateSection& out) const;
  void load(const StateSection& in);

 private:
  /// The store's columns, checked once to be the same on every rank (names and value sizes).
  std::vector<ColumnBase*> all_columns(ParticleStore& store);
  std::vector<ColumnBase*> named_columns(ParticleStore& store, std::span<const std::string> names);
  /// No halo: nothing to refresh until the next build_halo() (the store holds no ghosts).
  void forget_halo();

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  bool columns_checked_ = false;
  // Halo bookkeeping from the last build_halo(): particles sent to each rank (kind by kind) and,
  // for each rank that sent ghosts here, where each of its kinds' ghosts went in the store.
  std::vector<std::vector<Index>> halo_send_;
  struct GhostRun {
    int from = 0;
    std::size_t first = 0, count = 0;  // store index of the first ghost, ghosts in the run
  };
  std::vector<GhostRun> halo_recv_;  // in the order of the messages' records
  std::vector<std::size_t> halo_recv_count_;  // ghosts received from each rank
  ExchangeStats stats_;
};

}  // namespace engine::parallel
