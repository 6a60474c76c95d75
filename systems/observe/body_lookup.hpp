// SPDX-License-Identifier: MIT
#pragma once
/// @file Finding a free body (a floe) of the scene by its label, for the body observables.
#include "engine/scene/scene.hpp"
#include "engine/system/registry.hpp"

#include <fmt/format.h>

#include <string>

namespace systems::observe {

/// Body index of the floe named by `key` in the observable's table (default: the first floe).
/// Bodies are numbered as build_particles lays them out: tanks, solid boxes, then floes.
inline engine::Index floe_body_index(engine::SystemArgs& a, std::string_view key, bool required = false) {
  const auto& d = a.description;
  if (d.floes.empty()) a.params.fail("type", "this observable needs a floe in the scene");
  const std::string label = required ? a.params.require_string(key, "label of the floe")
                                     : a.params.get_string(key, d.floes.front().label, "label of the floe (default: the first)");
  std::string known;
  for (std::size_t i = 0; i < d.floes.size(); ++i) {
    if (d.floes[i].label == label) return static_cast<engine::Index>(d.tanks.size() + d.solid_boxes.size() + i);
    known += (i ? ", " : "") + d.floes[i].label;
  }
  a.params.fail(key, fmt::format("no floe is labelled '{}' (floes: {})", label, known));
}

}  // namespace systems::observe
