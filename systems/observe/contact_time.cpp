// SPDX-License-Identifier: MIT
#include "systems/observe/contact_time.hpp"

#include "systems/components/dem.hpp"
#include "systems/observe/body_lookup.hpp"

#include <limits>

namespace systems::observe {

ContactTime::ContactTime(engine::SystemArgs& a) : name_(a.params.require_string("name", "")), body_(floe_body_index(a, "body")) {}

void ContactTime::declare(engine::AccessList& a) const { a.read_if_present<ContactLog>().write<engine::Observables>(); }

void ContactTime::run(engine::StepContext& ctx) {
  double t = std::numeric_limits<double>::quiet_NaN();
  if (ctx.has<ContactLog>()) {
    const auto& log = ctx.resource<ContactLog>();
    if (as_size(body_) < log.bodies.size()) {
      const auto& e = log.bodies[as_size(body_)];
      if (e.contacts_ended > 0) t = e.first_end - e.first_begin;
    }
  }
  ctx.resource_mut<engine::Observables>().set(name_, t);
}

}  // namespace systems::observe
