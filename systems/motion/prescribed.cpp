// SPDX-License-Identifier: MIT
#include "systems/motion/prescribed.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"

namespace systems::motion {

void Prescribed::declare(engine::AccessList& a) const {
  a.read<engine::Clock>().write<engine::BodyStore>().write<engine::Position>().write<engine::Velocity>();
}

void Prescribed::run(engine::StepContext& ctx) {
  const auto& clock = ctx.clock();
  auto& bodies = ctx.resource_mut<engine::BodyStore>();
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  for (auto& b : bodies.bodies) {
    if (b.motion != engine::BodyMotion::Prescribed) continue;
    if (b.turns()) {
      // A turn about the hinge line (a flap paddle): every particle, and the centre of mass,
      // goes where the step's turn takes it, with the mean velocity over the step.
      const double turn = b.hinge_angle(clock.time + clock.dt) - b.hinge_angle(clock.time);
      const Eigen::AngleAxisd step(turn, b.hinge_axis);
      const engine::Mat3 r = step.toRotationMatrix();
      auto turned = [&](const engine::Vec3& p) { return engine::Vec3(b.hinge + r * (p - b.hinge)); };
      for (engine::Index i : b.particles) {
        const auto si = engine::as_size(i);
        const engine::Vec3 to = turned(pos[si]);
        vel[si] = (to - pos[si]) / clock.dt;
        pos[si] = to;
      }
      const engine::Vec3 com = turned(b.com);
      b.velocity = (com - b.com) / clock.dt;
      b.com = com;
      b.orientation = (Eigen::Quaterniond(step) * b.orientation).normalized();
      b.angular_velocity = (turn / clock.dt) * b.hinge_axis;
      continue;
    }
    // The solid ends the step where the history puts it, its particles moving with the mean
    // velocity over the step (Body::prescribed_step_velocity).
    const engine::Vec3 v = b.prescribed_step_velocity(clock.time, clock.dt);
    for (engine::Index i : b.particles) {
      pos[engine::as_size(i)] += clock.dt * v;
      vel[engine::as_size(i)] = v;
    }
    b.com += clock.dt * v;
    b.velocity = v;
  }
}

}  // namespace systems::motion
