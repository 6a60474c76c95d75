// SPDX-License-Identifier: MIT
#include "systems/couple/pressure_force.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/components/mps.hpp"

#include <cmath>

namespace systems::couple {

void PressureForce::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<engine::Kind>().read<Pressure>().read<WallNormal>().write<engine::BodyStore>();
}

void PressureForce::run(engine::StepContext& ctx) {
  auto& bodies = ctx.resource_mut<engine::BodyStore>().bodies;
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  const auto p = ctx.read<Pressure>();
  const auto normal = ctx.read<WallNormal>();
  const double area = std::pow(l0_, dim_ - 1);
  for (auto& b : bodies) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    bool floe = false;
    for (engine::Index i : b.particles) {
      const auto si = static_cast<std::size_t>(i);
      if (static_cast<engine::ParticleKind>(kind[si]) != engine::ParticleKind::FloeWall) continue;
      floe = true;
      const Vec3 df = -p[si] * area * (b.orientation * normal[si]);
      f += df;
      t += (pos[si] - b.com).cross(df);
    }
    if (!floe) continue;
    b.force_hydro = f, b.torque_hydro = t;
  }
}

}  // namespace systems::couple
