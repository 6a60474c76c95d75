// SPDX-License-Identifier: MIT
#include "systems/mps/correction.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/scene/floe.hpp"
#include "systems/scene/solid_box.hpp"
#include "systems/scene/wavemaker.hpp"

#include <cmath>

namespace systems::mps {

Correction::Correction(engine::SystemArgs& args) : fluid_(common::FluidParameters::read(args)) {
  settle_time_ = args.params.get_real("settle_time", 0.0, engine::Bounds::non_negative(),
                                      "quiet start: damp the fluid's velocities while t < settle_time [s] (0: off; not in the paper)");
  settle_tau_ = args.params.get_real("settle_tau", 0.01, engine::Bounds::positive(),
                                     "time constant of the quiet start's damping [s]");
  if (settle_time_ > 0) refuse_settling_over_an_event(args);
}

// The quiet start damps every fluid velocity while t < settle_time: it is for still water
// before the scene's event. Over a moving solid (the gate's release) or a free floe (free from
// t = 0) it would damp the event itself and say nothing, so such a scene is refused.
void Correction::refuse_settling_over_an_event(engine::SystemArgs& args) const {
  const auto& d = args.description;
  // A floe placed floating at rest (`waterline`, no initial velocity) has no event to damp: it
  // settles with the water around it, as in a tank filled before an experiment.
  for (const auto& f : scene::floes(d))
    if (!f.fixed && !(f.floating && f.velocity.squaredNorm() == 0.0 && f.angular_velocity.squaredNorm() == 0.0))
      args.params.fail("settle_time", fmt::format("{} s damps the fluid until then, but floe '{}' is free from t = 0 and would be "
                                                  "damped with it; accepted: 0 (off) in a scene with free floes that move, or "
                                                  "hold the floe (`fixed = true`), or float it at rest (`waterline`, no "
                                                  "velocity)", settle_time_, f.label));
  for (const auto& b : scene::solid_boxes(d)) {
    if (!b.moves()) continue;
    const double start = b.history.empty() ? b.motion_start : b.history.t_first();
    if (start < settle_time_)
      args.params.fail("settle_time", fmt::format("{} s overlaps the motion of solid box '{}', which starts at {} s: the quiet start "
                                                  "would damp the flow it drives; accepted: settle_time <= {} s, or start the motion "
                                                  "after the settling (motion_start >= {} s)", settle_time_, b.label, start, start,
                                                  settle_time_));
  }
  for (const auto& w : scene::wavemakers(d))
    if (w.start_time < settle_time_)
      args.params.fail("settle_time", fmt::format("{} s overlaps the waves of wavemaker '{}', which starts at {} s: the quiet start "
                                                  "would damp them; accepted: settle_time <= {} s, or start the paddle after the "
                                                  "settling (start_time, or its stroke_history's first time, >= {} s)", settle_time_, w.label, w.start_time,
                                                  w.start_time, settle_time_));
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
  const double v2 = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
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
