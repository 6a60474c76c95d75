// SPDX-License-Identifier: MIT
#pragma once
/// @file The Verlet-skin test: may some particle have moved more than skin/2 since the list was
/// built, by the end of this step? Shared by neighbour/cell_list (one process) and
/// parallel/migrate (all ranks vote, and the halo is rebuilt with the list).
#include "engine/core/types.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <span>

namespace systems::neighbour {

/// max |x - x_build| + 1.5 dt (max |u| + |g| dt) > skin / 2: the displacement so far plus what
/// the fastest particle, still accelerating under gravity, can add in this step's prediction
/// and correction (LAMMPS's "neigh_modify check yes", with the step's own motion ahead).
inline bool skin_exceeded(std::span<const engine::Vec3> pos, std::span<const engine::Vec3> ref,
                          std::span<const engine::Vec3> vel, double dt, double gravity, double skin) {
  struct Max {
    double disp2 = 0.0, speed2 = 0.0;
  };
  const Max m = oneapi::tbb::parallel_reduce(
      oneapi::tbb::blocked_range<std::size_t>(0, pos.size(), 4096), Max{},
      [&](const auto& r, Max acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          acc.disp2 = std::max(acc.disp2, (pos[i] - ref[i]).squaredNorm());
          acc.speed2 = std::max(acc.speed2, vel[i].squaredNorm());
        }
        return acc;
      },
      [](Max a, Max b) { return Max{std::max(a.disp2, b.disp2), std::max(a.speed2, b.speed2)}; });
  const double margin = 1.5 * dt * (std::sqrt(m.speed2) + gravity * dt);
  return std::sqrt(m.disp2) + margin > 0.5 * skin;
}

}  // namespace systems::neighbour
