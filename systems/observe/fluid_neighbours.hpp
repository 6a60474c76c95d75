// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/particle_store.hpp"
#include "systems/components/mps.hpp"

namespace systems::observe {

/// Number of fluid neighbours of particle i within r_e (from this step's interacting pairs);
/// the observables use it to tell connected water from isolated spray.
inline Index fluid_neighbours(const Interactions& inter, std::size_t i, engine::IndexRange fluid) {
  Index c = 0;
  for (std::size_t k = inter.begin(i); k < inter.end(i); ++k) c += fluid.contains(inter.index[k]);
  return c;
}

}  // namespace systems::observe
