// SPDX-License-Identifier: MIT
#include "systems/couple/pressure_force.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/components/mps.hpp"
#include "systems/mps/kernel.hpp"

#include <cmath>

namespace systems::couple {

using engine::Mat3;

PressureForce::PressureForce(engine::SystemArgs& a)
    : l0_(a.scene.spacing), density_(mps::FluidParameters::read(a).density), dim_(a.scene.dimension), gravity_(a.scene.gravity) {}

void PressureForce::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<engine::Kind>().read<Pressure>().read<WallArea>().write<engine::BodyStore>();
}

void PressureForce::run(engine::StepContext& ctx) {
  auto& bodies = ctx.resource_mut<engine::BodyStore>().bodies;
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  const auto p = ctx.read<Pressure>();
  const auto area = ctx.read<WallArea>();
  const double face = std::pow(l0_, dim_ - 1);
  for (auto& b : bodies) {
    if (b.particles.empty() || static_cast<engine::ParticleKind>(kind[static_cast<std::size_t>(b.particles.front())]) !=
                                   engine::ParticleKind::FloeWall)
      continue;  // tanks and boxes: their force is not needed
    // Pressure gradient of the fluid moving with the wall, in the body frame.
    const Vec3 g_eff = b.motion == engine::BodyMotion::Free && b.mass > 0 ? Vec3(-(b.force_hydro + b.force_contact) / b.mass) : gravity_;
    const Mat3 r = b.orientation.toRotationMatrix();
    const Vec3 head = density_ * 0.5 * l0_ * (r.transpose() * g_eff);  // rho (g - a) l0/2, body frame
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (engine::Index i : b.particles) {
      const auto si = static_cast<std::size_t>(i);
      if (static_cast<engine::ParticleKind>(kind[si]) != engine::ParticleKind::FloeWall) continue;
      const Vec3& a = area[si];
      // sum over the exposed faces n_f of P_face n_f, P_face = P_k + head . n_f (wet only)
      Vec3 pn = p[si] * a;
      if (p[si] > 0.0)
        for (int ax = 0; ax < 3; ++ax)
          if (a[ax] != 0.0) pn[ax] += std::abs(a[ax]) * head[ax];
      const Vec3 df = -face * (r * pn);
      f += df;
      t += (pos[si] - b.com).cross(df);
    }
    b.force_hydro = f, b.torque_hydro = t;
  }
}

}  // namespace systems::couple
