// SPDX-License-Identifier: MIT
#pragma once
#include "engine/run/simulation.hpp"
#include "systems/register_builtin.hpp"

#include <memory>
#include <string>
#include <vector>

namespace floe_bench {

inline const engine::SystemRegistry& registry() {
  static const engine::SystemRegistry r = [] {
    engine::SystemRegistry x;
    systems::register_builtin(x);
    return x;
  }();
  return r;
}

inline std::unique_ptr<engine::Simulation> scene(const std::string& name, const std::vector<std::string>& overrides) {
  return std::make_unique<engine::Simulation>(std::string(FLOE_SOURCE_DIR) + "/scenes/" + name, overrides, registry());
}

}  // namespace floe_bench
