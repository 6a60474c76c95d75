// SPDX-License-Identifier: MIT
#include "systems/dem/rigid_integrate.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"

#include <Eigen/LU>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <cmath>

namespace systems::dem {

using engine::Mat3;
using engine::Vec3;

void RigidIntegrate::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read_if_present<DemSubStep>()
      .read<engine::BodyOffset>()
      .read<engine::ParticleId>()
      .write<engine::BodyStore>()
      .write<engine::Position>()
      .write<engine::Velocity>();
}

void RigidIntegrate::advance(engine::Body& b, const Vec3& gravity, double dt) {
  // Every registered load (the fluid's, the contacts', any other system's), summed in
  // registration order from the first (not from zero: the same digits as a + b + ...).
  Vec3 load_force = Vec3::Zero(), load_torque = Vec3::Zero();
  for (std::size_t k = 0; k < b.loads.size(); ++k) {
    load_force = k == 0 ? b.loads[k].force : Vec3(load_force + b.loads[k].force);
    load_torque = k == 0 ? b.loads[k].torque : Vec3(load_torque + b.loads[k].torque);
  }
  const Vec3 force = load_force + b.mass * gravity;
  b.velocity += dt * force / b.mass;
  b.com += dt * b.velocity;
  b.angular_momentum += dt * load_torque;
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
  // Bodies in parallel, and the particles of a large body in parallel too (oneTBB nests).
  auto& all = bodies.bodies;
  oneapi::tbb::parallel_for(std::size_t{0}, all.size(), [&](std::size_t bi) {
    auto& b = all[bi];
    if (b.motion != engine::BodyMotion::Free) return;
    advance(b, gravity_, dt);
    if (!b.com.allFinite() || !b.angular_velocity.allFinite())
      ctx.fail("body '{}' has a non-finite state (centre of mass or angular velocity)", b.label);
    const Mat3 r = b.orientation.toRotationMatrix();
    auto place = [&](std::size_t p) {
      const auto si = as_size(b.particles[p]);
      const Vec3 arm = r * offset[si];
      pos[si] = b.com + arm;
      vel[si] = b.velocity + b.angular_velocity.cross(arm);
    };
    if (b.particles.size() < 8192) {
      for (std::size_t p = 0; p < b.particles.size(); ++p) place(p);
    } else {
      oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, b.particles.size(), 4096), [&](const auto& range) {
        for (std::size_t p = range.begin(); p != range.end(); ++p) place(p);
      });
    }
  });
}

}  // namespace systems::dem
