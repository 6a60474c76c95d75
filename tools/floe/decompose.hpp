// SPDX-License-Identifier: MIT
#pragma once
/// @file `floe decompose` (MPI build only): how a scene's particles split over the ranks.
#include "engine/run/simulation.hpp"

#include <string>
#include <vector>

namespace floe_cli {

struct DecomposeOptions {
  int axis = 0;                  ///< slabs cut along x (0), y (1) or z (2)
  std::vector<double> weights;   ///< per particle kind, for the balance (empty: 1 each)
  double width = 0.0;            ///< halo width [m]; 0: the neighbour list's cut-off
};

/// Builds the scene on every rank, keeps each rank's slab (balanced by the weights), builds the
/// halo and prints, from rank 0, each rank's owned particles and ghosts by kind, its halo
/// neighbours and the bytes a refresh of positions and velocities sends. Collective.
int run_decompose(engine::Simulation& sim, const DecomposeOptions& options);

}  // namespace floe_cli
