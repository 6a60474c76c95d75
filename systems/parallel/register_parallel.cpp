// SPDX-License-Identifier: MIT
/// @file The registry file of the MPI build's systems: one line per system.
#include "systems/parallel/register_parallel.hpp"

#include "systems/mps/pressure_poisson_distributed.hpp"
#include "systems/parallel/halo_refresh.hpp"
#include "systems/parallel/migrate.hpp"

namespace systems {

void register_parallel(engine::SystemRegistry& r) {
  r.add<parallel::Migrate>("(ranks) vote on the neighbour rebuild; rebalance, migrate and rebuild the halo");
  r.add<parallel::RefreshPredicted>("(ranks) ghosts' position and velocity after the prediction");
  r.add<parallel::RefreshCollided>("(ranks) ghosts' position and velocity after the collision");
  r.add<parallel::RefreshDensity>("(ranks) ghosts' number density");
  r.add<parallel::RefreshSurface>("(ranks) ghosts' free-surface flag");
  r.add<parallel::RefreshPressure>("(ranks) ghosts' pressure after the PPE");
  r.add<parallel::RefreshCorrected>("(ranks) ghosts' position and velocity after the correction");
  r.add<mps::PressurePoissonDistributed>("(ranks) pressure Poisson equation over the ranks by hypre PCG + BoomerAMG, Eqs. 14-15");
}

}  // namespace systems
