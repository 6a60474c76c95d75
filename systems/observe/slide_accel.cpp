// SPDX-License-Identifier: MIT
#include "systems/observe/slide_accel.hpp"

#include "engine/store/body_store.hpp"
#include "systems/observe/body_lookup.hpp"

namespace systems::observe {

SlideAccel::SlideAccel(engine::SystemArgs& a) : name_(a.params.require_string("name", "")), body_(floe_body_index(a, "body")) {
  direction_ = a.params.require_vector("direction", a.scene.dimension, "direction the acceleration is measured along");
  if (!(direction_.norm() > 0)) a.params.fail("direction", "must not be zero");
  direction_.normalize();
  t_begin_ = a.params.get_real("t_begin", 0.0, engine::Bounds::non_negative(), "start of the fit window [s]");
  t_end_ = a.params.get_real("t_end", 1e300, engine::Bounds::non_negative(), "end of the fit window [s]");
}

void SlideAccel::declare(engine::AccessList& a) const {
  a.read<engine::Clock>().read<engine::BodyStore>().write<engine::Observables>();
}

void SlideAccel::run(engine::StepContext& ctx) {
  const double t = ctx.clock().time;  // observers run after the step, the clock already advanced
  const auto& b = ctx.resource<engine::BodyStore>().bodies[engine::as_size(body_)];
  if (t >= t_begin_ && t <= t_end_) {
    const double v = b.velocity.dot(direction_);
    n_ += 1, st_ += t, sv_ += v, stt_ += t * t, stv_ += t * v;
  }
  const double den = n_ * stt_ - st_ * st_;
  ctx.resource_mut<engine::Observables>().set(name_, n_ >= 2 && den > 0 ? (n_ * stv_ - st_ * sv_) / den : 0.0);
}

}  // namespace systems::observe
