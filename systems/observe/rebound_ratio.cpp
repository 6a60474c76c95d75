// SPDX-License-Identifier: MIT
#include "systems/observe/rebound_ratio.hpp"

#include "engine/store/body_store.hpp"
#include "systems/components/dem.hpp"
#include "systems/observe/body_lookup.hpp"

#include <limits>

namespace systems::observe {

ReboundRatio::ReboundRatio(engine::SystemArgs& a) : name_(a.params.require_string("name", "")) {
  body_ = floe_body_index(a, "body");
  if (a.params.has("other")) other_ = floe_body_index(a, "other", true);
}

void ReboundRatio::declare(engine::AccessList& a) const { a.read_if_present<ContactLog>().write<engine::Observables>(); }

void ReboundRatio::run(engine::StepContext& ctx) {
  double e = std::numeric_limits<double>::quiet_NaN();
  if (ctx.has<ContactLog>()) {
    const auto& log = ctx.resource<ContactLog>();
    if (as_size(std::max(body_, other_)) < log.bodies.size()) {
      const auto& a = log.bodies[as_size(body_)];
      if (a.contacts_ended > 0) {
        engine::Vec3 before = a.velocity_before, after = a.velocity_after;
        if (other_ >= 0) {
          const auto& b = log.bodies[as_size(other_)];
          before -= b.velocity_before, after -= b.velocity_after;
        }
        if (before.norm() > 0.0) e = -after.dot(before.normalized()) / before.norm();
      }
    }
  }
  ctx.resource_mut<engine::Observables>().set(name_, e);
}

}  // namespace systems::observe
