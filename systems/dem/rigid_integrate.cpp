// SPDX-License-Identifier: MIT
#include "systems/dem/rigid_integrate.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"

#include <Eigen/LU>

#include <cmath>

namespace systems::dem {

using engine::Mat3;
using engine::Vec3;

void RigidIntegrate::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<DemSubStep>()
      .read<engine::BodyOffset>()
      .read<engine::ParticleId>()
      .write<engine::BodyStore>()
      .write<engine::Position>()
      .write<engine::Velocity>();
}

void RigidIntegrate::advance(engine::Body& b, const Vec3& gravity, double dt) {
  const Vec3 force = b.force_hydro + b.force_contact + b.mass * gravity;
  b.velocity += dt * force / b.mass;
  b.com += dt * b.velocity;
  b.angular_momentum += dt * (b.torque_hydro + b.torque_contact);
  // w at the start of the rotation, then the exact rotation by |w| dt about w.
  const Vec3 w = b.inertia_world().inverse() * b.angular_momentum;
  const double angle = w.norm() * dt;
  if (angle > 0.0) b.orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized())) * b.orientation).normalized();
  b.angular_velocity = b.inertia_world().inverse() * b.angular_momentum;
}

void RigidIntegrate::run(engine::StepContext& ctx) {
  // Inside dem/subcycle the step is the sub-step.
  const double sub_dt = ctx.has<DemSubStep>() ? ctx.resource<DemSubStep>().dt : 0.0;
  const double dt = sub_dt > 0 ? sub_dt : ctx.clock().dt;
  auto& bodies = ctx.resource_mut<engine::BodyStore>();
  const auto offset = ctx.read<engine::BodyOffset>();
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  for (auto& b : bodies.bodies) {
    if (b.motion != engine::BodyMotion::Free) continue;
    advance(b, gravity_, dt);
    if (!b.com.allFinite() || !b.angular_velocity.allFinite())
      ctx.fail("body '{}' has a non-finite state (centre of mass or angular velocity)", b.label);
    const Mat3 r = b.orientation.toRotationMatrix();
    for (engine::Index i : b.particles) {
      const auto si = static_cast<std::size_t>(i);
      const Vec3 arm = r * offset[si];
      pos[si] = b.com + arm;
      vel[si] = b.velocity + b.angular_velocity.cross(arm);
    }
  }
}

}  // namespace systems::dem
