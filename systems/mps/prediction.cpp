// SPDX-License-Identifier: MIT
#include "systems/mps/prediction.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>
#include <vector>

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
  // Two passes: every Laplacian sees the velocities of the previous step. Each row in two
  // phases: its entries inside r_e are packed first, branch-free (the list holds the skin too,
  // and about half its entries lie beyond r_e in no pattern a branch predicts), then weighed in
  // a loop with no branch (the square roots and divisions vectorise) and summed in list order:
  // the same terms in the same order as a loop that skips the far entries, so the same digits.
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    Vec3 lap = Vec3::Zero();
    if (visc > 0.0) {
      thread_local std::vector<Index> near;
      thread_local std::vector<double> weight;
      const std::size_t length = nl.end(si) - nl.begin(si);
      if (near.size() < length) near.resize(length), weight.resize(length);
      const Vec3 pi = pos[si];
      std::size_t inside = 0;
      for (std::size_t k = nl.begin(si); k < nl.end(si); ++k) {
        const Index j = nl.index[k];
        const double r2 = (pos[as_size(j)] - pi).squaredNorm();
        near[inside] = j, weight[inside] = r2;
        inside += r2 < re2;
      }
      // w(sqrt(r2)) for r2 < re2 (weight() would test r < r_e again: a root that rounds up to
      // r_e gives w = 0 either way).
      for (std::size_t q = 0; q < inside; ++q) weight[q] = kernel.weight_inside(std::sqrt(weight[q]));
      const Vec3 vi = vel[si];
      for (std::size_t q = 0; q < inside; ++q) lap += (vel[as_size(near[q])] - vi) * weight[q];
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
