// SPDX-License-Identifier: MIT
#include "systems/observe/front_arrival.hpp"

#include "engine/scene/scene.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "systems/observe/surge_front.hpp"
#include "systems/scene/fluid_block.hpp"
#include "systems/scene/tank.hpp"

#include <cmath>
#include <limits>

namespace systems::observe {

FrontArrival::FrontArrival(engine::SystemArgs& a)
    : name_(a.params.require_string("name", "")), l0_(a.scene.spacing), arrival_(std::numeric_limits<double>::quiet_NaN()),
      ranks_(a.scene.ranks) {
  const auto& tanks = scene::tanks(a.description);
  if (!a.params.has("wall_x") && tanks.empty()) a.params.fail("wall_x", "give the wall's x: the scene has no tank");
  wall_x_ = a.params.get_real("wall_x", tanks.empty() ? 0.0 : tanks.front().max.x(), {},
                              "x of the wall the front runs to [m] (default: the first tank's downstream end)");
  threshold_ = wall_x_ - a.params.get_real("within", 1.0, engine::Bounds::non_negative(),
                                           "the front has arrived within this many l0 of the wall") * l0_;
  const double bed_z = a.params.get_real("bed_z", 0.0, {}, "height of the bed [m]");
  const double still = a.params.get_real("still_depth", 0.0, engine::Bounds::non_negative(),
                                         "depth of still water ahead of the front [m] (0: a dry bed)");
  z_lo_ = still > 0.0 ? bed_z + still + l0_ : -std::numeric_limits<double>::infinity();
  z_hi_ = (still > 0.0 ? z_lo_ : bed_z) +
          a.params.get_real("band", 3.0, engine::Bounds::positive(), "height of the band that counts, in l0") * l0_;
  min_neighbours_ = a.params.get_int("min_neighbours", 3, engine::Bounds::closed(0, 1000),
                                     "fewest fluid neighbours within r_e for a particle to count (not spray)");
  // The front starts at the edge of the water that is higher than the still layer (the
  // reservoir): the first crossing is interpolated from there.
  for (const auto& b : scene::fluid_blocks(a.description))
    if (b.max.z() > bed_z + still + l0_) last_x_ = std::max(last_x_, b.max.x());
}

void FrontArrival::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().read<engine::Clock>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void FrontArrival::run(engine::StepContext& ctx) {
  const double t = ctx.clock().time;  // observers run after the step, the clock already advanced
  if (std::isnan(arrival_)) {
    const double x = front_x(ctx, z_lo_, z_hi_, min_neighbours_, l0_);
    if (!std::isnan(x)) {
      if (x >= threshold_)
        arrival_ = x > last_x_ ? last_t_ + (t - last_t_) * std::clamp((threshold_ - last_x_) / (x - last_x_), 0.0, 1.0) : t;
      last_t_ = t, last_x_ = x;
    }
  }
  ctx.resource_mut<engine::Observables>().set(name_, arrival_);
}

}  // namespace systems::observe
