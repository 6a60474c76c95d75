// SPDX-License-Identifier: MIT
#include "systems/observe/surge_front.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/observe/fluid_neighbours.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>
#include <limits>

namespace systems::observe {

using systems::ParticleKind;
using common::parallel_max;

SurgeFront::SurgeFront(engine::SystemArgs& a) : l0_(a.scene.spacing), ranks_(a.scene.ranks) {
  name_ = a.params.require_string("name", "");
  origin_x_ = a.params.get_real("origin_x", 0.0, {}, "x of the back wall the front is measured from [m]");
  bed_z_ = a.params.get_real("bed_z", 0.0, {}, "height of the bed [m]");
  const double band = a.params.get_real("band", 3.0, engine::Bounds::positive(), "height of the band that counts, in l0") * l0_;
  const double still = a.params.get_real("still_depth", 0.0, engine::Bounds::non_negative(),
                                         "depth of still water ahead of the front [m] (0: a dry bed)");
  // On a wet bed the front is the bore: water higher than the still layer by more than l0.
  z_lo_ = still > 0.0 ? bed_z_ + still + l0_ : -std::numeric_limits<double>::infinity();
  z_hi_ = (still > 0.0 ? z_lo_ : bed_z_) + band;
  min_neighbours_ = a.params.get_int("min_neighbours", 3, engine::Bounds::closed(0, 1000),
                                     "fewest fluid neighbours within r_e for a particle to count (not spray)");
}

void SurgeFront::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

double front_x(engine::StepContext& ctx, double z_lo, double z_hi, long min_neighbours, double l0) {
  const auto pos = ctx.read<engine::Position>();
  const auto& inter = ctx.resource<Interactions>();
  const auto fluid = ctx.range(ParticleKind::Fluid);  // neighbours: ghosts count
  const auto own = ctx.layout().owned_range(ParticleKind::Fluid);
  const double x = ctx.all_max(common::parallel_max(own.begin, own.end, [&](Index i) {
    const auto si = as_size(i);
    if (pos[si].z() < z_lo || pos[si].z() > z_hi) return -1e300;
    if (fluid_neighbours(inter, si, fluid) < min_neighbours) return -1e300;
    return pos[si].x();
  }));
  return x > -1e299 ? x + 0.5 * l0 : std::numeric_limits<double>::quiet_NaN();
}

void SurgeFront::run(engine::StepContext& ctx) {
  const double x = front_x(ctx, z_lo_, z_hi_, min_neighbours_, l0_);
  ctx.resource_mut<engine::Observables>().set(name_, std::isnan(x) ? 0.0 : x - origin_x_);
}

}  // namespace systems::observe
