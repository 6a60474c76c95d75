// SPDX-License-Identifier: MIT
#include "systems/observe/drift.hpp"

#include "engine/store/body_store.hpp"
#include "systems/observe/body_lookup.hpp"
#include "systems/scene/floe.hpp"

namespace systems::observe {

Drift::Drift(engine::SystemArgs& a) : name_(a.params.require_string("name", "")) {
  if (a.params.has("body")) body_ = floe_body_index(a, "body", true);
  // The start positions of the floes, as the scene places them.
  for (const auto& f : scene::floes(a.description)) start_.push_back(f.centre);
}

void Drift::declare(engine::AccessList& a) const { a.read<engine::BodyStore>().write<engine::Observables>(); }

void Drift::run(engine::StepContext& ctx) {
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  const std::size_t first = bodies.size() - start_.size();
  for (std::size_t i = 0; i < start_.size(); ++i) {
    if (body_ >= 0 && engine::as_size(body_) != first + i) continue;
    max_ = std::max(max_, (bodies[first + i].com - start_[i]).norm());
  }
  ctx.resource_mut<engine::Observables>().set(name_, max_);
}

}  // namespace systems::observe
