// SPDX-License-Identifier: MIT
#include "systems/mps/correction.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>

namespace systems::mps {

Correction::Correction(engine::SystemArgs& args) : fluid_(FluidParameters::read(args)) {
  settle_time_ = args.params.get_real("settle_time", 0.0, engine::Bounds::non_negative(),
                                      "quiet start: damp the fluid's velocities while t < settle_time [s] (0: off; not in the paper)");
  settle_tau_ = args.params.get_real("settle_tau", 0.01, engine::Bounds::positive(),
                                     "time constant of the quiet start's damping [s]");
}

void Correction::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<PressureGradient>()
      .read<engine::ParticleId>()
      .write<engine::Position>()
      .write<engine::Velocity>();
}

void Correction::run(engine::StepContext& ctx) {
  const double dt = ctx.clock().dt;
  const auto grad = ctx.read<PressureGradient>();
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const Index owned_end = ctx.layout().owned_range(systems::ParticleKind::Fluid).end;  // ghosts: counted by their owner
  const double k = dt / fluid_.density;
  const double keep = ctx.clock().time < settle_time_ ? std::exp(-dt / settle_tau_) : 1.0;
  const double v2 = parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    const Vec3 du = -k * grad[si];
    vel[si] += du;
    pos[si] += dt * du;
    vel[si] *= keep;  // 1 except during a quiet start
    return i < owned_end ? vel[si].squaredNorm() : 0.0;
  });
  if (!std::isfinite(v2)) {
    for (Index i = fluid.begin; i < fluid.end; ++i)
      if (!vel[as_size(i)].allFinite())
        ctx.fail("fluid particle {} has a non-finite velocity after the pressure correction",
                 ctx.read<engine::ParticleId>()[as_size(i)]);
  }
  const double mass = fluid_.density * std::pow(fluid_.kernel.l0, ctx.scene().dimension);
  ctx.report("kinetic_energy", 0.5 * mass * v2, engine::OverRanks::Sum);
  ctx.report("fluid_count", static_cast<double>(owned_end - fluid.begin), engine::OverRanks::Sum);
}

}  // namespace systems::mps
