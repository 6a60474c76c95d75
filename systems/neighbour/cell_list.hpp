// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"

namespace systems::neighbour {

/// Cell-linked neighbour list with a Verlet skin, built in parallel.
///
/// The domain is cut into cubic cells of side cutoff / k (cutoff = r_e + skin, k =
/// cells_per_cutoff, default 2); every particle with a row (fluid, wall, floe wall; a wall
/// particle only when fluid is within reach) lists all particles in the (2k + 1)^d surrounding
/// cells closer than the cutoff. The list is rebuilt only when some particle may have moved
/// more than skin/2 since
/// the last build (max displacement so far + 1.5 dt (u_max + |g| dt) > skin / 2), so one list
/// serves every operator of several steps (at C_r = 0.2 and skin 0.4 l0 the fastest particles
/// force a build most steps: the skin is sized for correctness, the build for speed: positions
/// are copied in cell order and each (y, z) row of the stencil is one contiguous span). Every `sort_every` builds the fluid particles are
/// reordered by cell (all columns), which keeps neighbours close in memory.
/// A particle outside the domain is a numerical failure naming its id and position, unless
/// `escaped_fluid = "park"`: a fluid particle that left the domain (splash thrown out of an
/// open tank) is then taken out of the flow — put at rest on its own spot of a row along the
/// bottom of the domain, more than a cutoff from every other particle, where it has no
/// neighbours (P = 0, no force on anything) — and counted in the diagnostic `fluid_parked`
/// (the first few are named on stderr). The loader refuses "park" when the domain leaves no
/// such room below the lowest particle. DualSPHysics likewise excludes particles leaving its
/// domain; floe keeps them, so the particle count and the output layout do not change.
/// Units: lengths in m. Reference: the cell-linked list of Koshizuka & Oka (1996) and Verlet
/// (1967) lists; the skin test follows LAMMPS's "neigh_modify check yes".
class CellList final : public engine::SystemBase<CellList> {
 public:
  static constexpr std::string_view kName = "neighbour/cell_list";
  static constexpr engine::Phase kPhase = engine::Phase::Neighbour;
  explicit CellList(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  /// Rows for every particle, ghosts too, rebuilt when parallel/migrate rebuilt the halo.
  /// On several ranks the list is rebuilt when parallel/migrate asks (after the halo), and the
  /// parking table is shared: the ranks gather the ids of their newly escaped fluid, give out
  /// spots in id order (the same table on every rank) and each moves the copies it holds.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;

  /// Rebuilds now (also used by tests and benchmarks).
  void build(engine::StepContext& ctx);
  /// The list's reach, r_e + skin [m]: also the width of a domain decomposition's halo.
  double cutoff() const { return cutoff_; }
  /// NeighbourList::halo_width: the reach of the cell stencil, (cells_per_cutoff + 1) cells.
  double halo_width() const { return cell_ * static_cast<double>(reach_ + 1); }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put_vector("parked", parked_); }
  void load(const engine::StateSection& in) override {
    in.get_vector("parked", parked_);
  }
 private:
  /// Bins the particles by cell at their current positions, or (current = false) at those of
  /// the last build.
  void bin(engine::StepContext& ctx, bool current);
  /// Fills the list's rows from the current positions or those of the last build.
  void fill(engine::StepContext& ctx, bool current);
  /// Rebuilds the list a checkpoint left out, from the positions it was built from.
  void restore(engine::StepContext& ctx);
  void setup(engine::StepContext& ctx) override;
  /// Moves escaped fluid particles to their parking spots (at every build; collective on
  /// several ranks: see runs_on_ranks()).
  void park_escaped(engine::StepContext& ctx);
  bool park_{};
  std::vector<Vec3> spots_;                           // parking spots, in use order
  std::vector<std::pair<std::int32_t, std::size_t>> parked_;  // particle id -> spot
  double l0_ = 0.0;
  double cutoff_ = 0.0, skin_ = 0.0, cell_ = 0.0;
  float cutoff2_float_ = 0.0f;  // squared cutoff of the float candidate test, rounding margin included
  long sort_every_{};
  long reach_{};  // cells per cutoff
  int dim_ = 3;
  int ranks_ = 1;
  Vec3 origin_ = Vec3::Zero();
  long n_[3] = {1, 1, 1};
  double gravity_ = 0.0;
  std::vector<std::uint32_t> cell_start_;  // first particle of each cell (cell_particles_), n at the end
  std::vector<Index> cell_particles_, particle_cell_;
  std::vector<std::uint8_t> wet_cell_;
  std::vector<float> cell_x_, cell_y_, cell_z_;  // positions in cell order, from the domain's corner
  std::size_t initial_chunk_capacity_ = 0;  // room of a chunk of rows at the first build [entries]
  std::vector<std::size_t> chunk_used_;     // entries each chunk of rows holds
};

}  // namespace systems::neighbour
