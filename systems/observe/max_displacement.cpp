// SPDX-License-Identifier: MIT
#include "systems/observe/max_displacement.hpp"

#include "engine/scene/scene.hpp"
#include "engine/store/body_store.hpp"
#include "systems/scene/floe.hpp"

#include <cmath>

namespace systems::observe {

MaxDisplacement::MaxDisplacement(engine::SystemArgs& a) {
  const std::string name = a.params.require_string("name", "");
  const std::string axis = a.params.get_choice("axis", "x", {"x", "y", "z"}, "direction of the displacement");
  axis_ = axis == "x" ? 0 : axis == "y" ? 1 : 2;
  if (a.scene.dimension == 2 && axis_ == 1) a.params.fail("axis", "a 2D scene moves in x and z");
  t_end_ = a.params.get_real("t_end", 1.5, engine::Bounds::positive(), "end of the window [s] (paper Fig. 16: 1.5 s)");
  const auto& floes = scene::floes(a.description);
  if (floes.empty()) a.params.fail("type", "this observable needs a floe in the scene");
  for (const auto& f : floes) {
    names_.push_back(name + "_" + f.label);
    body_.push_back(engine::as_size(f.body));
    start_.push_back(f.centre[axis_]);  // where the scene places it
    max_.push_back(0.0);
  }
}

void MaxDisplacement::declare(engine::AccessList& a) const {
  a.read<engine::BodyStore>().read<engine::Clock>().write<engine::Observables>();
}

void MaxDisplacement::run(engine::StepContext& ctx) {
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  const bool in_window = ctx.clock().time <= t_end_ * (1.0 + 1e-9);
  auto& obs = ctx.resource_mut<engine::Observables>();
  for (std::size_t i = 0; i < start_.size(); ++i) {
    if (in_window) max_[i] = std::max(max_[i], std::abs(bodies[body_[i]].com[axis_] - start_[i]));
    obs.set(names_[i], max_[i]);
  }
}

}  // namespace systems::observe
