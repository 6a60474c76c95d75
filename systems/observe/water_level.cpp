// SPDX-License-Identifier: MIT
#include "systems/observe/water_level.hpp"

namespace systems::observe {

WaterLevel::WaterLevel(engine::SystemArgs& a) : ranks_(a.scene.ranks) {
  name_ = a.params.require_string("name", "");
  gauge_ = GaugeLine::read(a);
}

void WaterLevel::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void WaterLevel::run(engine::StepContext& ctx) { ctx.resource_mut<engine::Observables>().set(name_, gauge_.level(ctx)); }

}  // namespace systems::observe
