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
