// SPDX-License-Identifier: MIT
#include "systems/waves/damping_zone.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::waves {

DampingZone::DampingZone(engine::SystemArgs& a) : zones_(scene::damping_zones(a.description)) {
  if (zones_.empty()) a.params.fail("type", "waves/damping_zone needs a [[damping_zone]] in the scene");
}

void DampingZone::declare(engine::AccessList& a) const {
  a.read<engine::Clock>().read<engine::Position>().write<engine::Velocity>();
}

void DampingZone::run(engine::StepContext& ctx) {
  const double dt = ctx.clock().dt;
  const auto pos = ctx.read<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  common::parallel_range(fluid.begin, fluid.end, [&](engine::Index i) {
    const auto si = engine::as_size(i);
    double sigma = 0.0;
    for (const auto& z : zones_) sigma += z.rate(pos[si].x());
    if (sigma > 0.0) vel[si] /= 1.0 + sigma * dt;
  });
}

}  // namespace systems::waves
