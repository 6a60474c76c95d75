// SPDX-License-Identifier: MIT
#include "systems/observe/water_level.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/observe/fluid_neighbours.hpp"
#include "systems/components/particle_kind.hpp"

#include <fmt/format.h>

namespace systems::observe {

WaterLevel::WaterLevel(engine::SystemArgs& a) : l0_(a.scene.spacing), dim_(a.scene.dimension), ranks_(a.scene.ranks) {
  name_ = a.params.require_string("name", "");
  x_ = a.params.require_real("x", {}, "x of the gauge [m]");
  if (dim_ == 3) y_ = a.params.require_real("y", {}, "y of the gauge [m]");
  auto inside = [&](const char* key, double v, int ax) {
    if (v < a.scene.domain_min[ax] || v > a.scene.domain_max[ax])
      a.params.fail(key, fmt::format("the gauge lies outside the domain ({} m, domain {} to {} m): it would always read bed_z", v,
                                     a.scene.domain_min[ax], a.scene.domain_max[ax]));
  };
  inside("x", x_, 0);
  if (dim_ == 3) inside("y", y_, 1);
  bed_z_ = a.params.get_real("bed_z", 0.0, {}, "height of the bed [m] (reported when the gauge is dry)");
  min_neighbours_ = a.params.get_int("min_neighbours", 3, engine::Bounds::closed(0, 1000),
                                     "fewest fluid neighbours within r_e for a particle to count (not spray)");
}

void WaterLevel::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void WaterLevel::run(engine::StepContext& ctx) {
  const auto pos = ctx.read<engine::Position>();
  const auto& inter = ctx.resource<Interactions>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);  // neighbours: ghosts count
  const auto own = ctx.layout().owned_range(systems::ParticleKind::Fluid);
  const double z = ctx.all_max(common::parallel_max(own.begin, own.end, [&](Index i) {
    const auto si = as_size(i);
    if (std::abs(pos[si].x() - x_) > l0_ || (dim_ == 3 && std::abs(pos[si].y() - y_) > l0_)) return -1e300;
    if (fluid_neighbours(inter, si, fluid) < min_neighbours_) return -1e300;
    return pos[si].z();
  }));
  ctx.resource_mut<engine::Observables>().set(name_, z > -1e299 ? z + 0.5 * l0_ : bed_z_);
}

}  // namespace systems::observe
