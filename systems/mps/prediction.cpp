// SPDX-License-Identifier: MIT
#include "systems/mps/prediction.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>

namespace systems::mps {

Prediction::Prediction(engine::SystemArgs& a) : fluid_(common::FluidParameters::read(a)), gravity_(a.scene.gravity) {}

void Prediction::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<NeighbourList>()
      .write<engine::Position>()
      .write<engine::Velocity>()
      .write<ExplicitAcceleration>();
}

void Prediction::run(engine::StepContext& ctx) {
  const double dt = ctx.clock().dt;
  const auto& nl = ctx.resource<NeighbourList>();
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  auto acc = ctx.write<ExplicitAcceleration>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const double visc = fluid_.viscosity * fluid_.kernel.laplacian_factor();
  const auto& kernel = fluid_.kernel;
  const double re2 = kernel.re * kernel.re;
  // Two passes: every Laplacian sees the velocities of the previous step.
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    Vec3 lap = Vec3::Zero();
    if (visc > 0.0)
      for (std::size_t k = nl.begin(si); k < nl.end(si); ++k) {
        const auto j = as_size(nl.index[k]);
        // The list holds the skin too: about half its entries lie beyond r_e, where w = 0;
        // skipping them before the square root changes no sum.
        const double r2 = (pos[j] - pos[si]).squaredNorm();
        if (r2 >= re2) continue;
        lap += (vel[j] - vel[si]) * kernel.weight(std::sqrt(r2));
      }
    acc[si] = visc * lap + gravity_;
  });
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    vel[si] += dt * acc[si];
    pos[si] += dt * vel[si];
  });
}

}  // namespace systems::mps
