// SPDX-License-Identifier: MIT
#include "systems/observe/fluid_energy.hpp"

#include "engine/scene/scene.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/kernel.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>

namespace systems::observe {

FluidEnergy::FluidEnergy(engine::SystemArgs& a)
    : name_(a.params.require_string("name", "")), gain_name_(name_ + "_gain"), gravity_(a.scene.gravity) {
  const auto fluid = common::FluidParameters::read(a);
  particle_mass_ = fluid.density * std::pow(a.scene.spacing, a.scene.dimension);
}

void FluidEnergy::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<engine::Velocity>().write<engine::Observables>();
}

double FluidEnergy::energy(engine::StepContext& ctx) const {
  const auto pos = ctx.read<engine::Position>();
  const auto vel = ctx.read<engine::Velocity>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  return particle_mass_ * common::parallel_sum(fluid.begin, fluid.end, [&](engine::Index i) {
    const auto si = engine::as_size(i);
    return 0.5 * vel[si].squaredNorm() - gravity_.dot(pos[si]);
  });
}

void FluidEnergy::setup(engine::StepContext& ctx) { first_ = energy(ctx); }  // the state at t = 0

void FluidEnergy::run(engine::StepContext& ctx) {
  const double e = energy(ctx);
  max_gain_ = std::max(max_gain_, e - first_);
  auto& obs = ctx.resource_mut<engine::Observables>();
  obs.set(name_, e);
  obs.set(gain_name_, max_gain_);
}

}  // namespace systems::observe
