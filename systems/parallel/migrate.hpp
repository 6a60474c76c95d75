// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"

namespace systems::parallel {

/// Migration and halo build of a run on several ranks (MPI build), at every neighbour rebuild.
///
/// The ranks vote: if on any of them some particle may have moved more than skin/2 since the
/// last build (the Verlet-skin test of neighbour/cell_list, systems/neighbour/skin_check.hpp),
/// all of them rebuild. A rebuild moves the slab cuts so that each rank holds the same weight of
/// particles (every `balance_every` rebuilds; the weights per kind say what a particle costs),
/// sends every owned particle that left its slab to its new owner with all its columns, appends
/// as ghosts the other ranks' particles within the neighbour list's halo width of the slab
/// (NeighbourList::halo_width: 1.5 (r_e + skin), since which wall particles get a row is
/// decided from whole cells of the stencil; the pairs alone need r_e + skin), renumbers each
/// body's particle list, and asks the cell list to rebuild. Between
/// rebuilds no particle moves more than skin/2, so every pair within r_e of an owned particle
/// is between particles this rank holds: the halo stays complete until the next vote says
/// otherwise. Units: m, s. Reference: LAMMPS's reneighbouring ("exchange" and "borders",
/// Plimpton 1995, J. Comput. Phys. 117: 1-19), with slabs in place of its processor grid.
class Migrate final : public engine::SystemBase<Migrate> {
 public:
  static constexpr std::string_view kName = "parallel/migrate";
  static constexpr engine::Phase kPhase = engine::Phase::Neighbour;
  explicit Migrate(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;
  bool runs_on_ranks() const override { return true; }

 private:
  double gravity_ = 0.0;
  long balance_every_ = 1;
  std::vector<double> weights_;
};

}  // namespace systems::parallel
