// SPDX-License-Identifier: MIT
#include "systems/observe/energy_gain.hpp"

#include "engine/store/body_store.hpp"

#include <cmath>

namespace systems::observe {

EnergyGain::EnergyGain(engine::SystemArgs& a) : name_(a.params.require_string("name", "")), gravity_(a.scene.gravity) {}

void EnergyGain::declare(engine::AccessList& a) const { a.read<engine::BodyStore>().write<engine::Observables>(); }

double EnergyGain::mechanical_energy(const engine::BodyStore& bodies, const engine::Vec3& g) {
  double e = 0.0;
  for (const auto& b : bodies.bodies) {
    if (b.motion != engine::BodyMotion::Free) continue;
    e += 0.5 * b.mass * b.velocity.squaredNorm() + 0.5 * b.angular_velocity.dot(b.angular_momentum) - b.mass * g.dot(b.com);
  }
  return e;
}

void EnergyGain::setup(engine::StepContext& ctx) { initial_ = mechanical_energy(ctx.resource<engine::BodyStore>(), gravity_); }

void EnergyGain::run(engine::StepContext& ctx) {
  max_gain_ = std::max(max_gain_, mechanical_energy(ctx.resource<engine::BodyStore>(), gravity_) - initial_);
  ctx.resource_mut<engine::Observables>().set(name_, max_gain_);
}

}  // namespace systems::observe
