// SPDX-License-Identifier: MIT
#pragma once
/// @file The registry of every built-in system, made once per fuzz process.
#include "engine/registry/registry.hpp"
#include "systems/register_builtin.hpp"

namespace floe_fuzz {

inline const engine::SystemRegistry& registry() {
  static const engine::SystemRegistry r = [] {
    engine::SystemRegistry reg;
    systems::register_builtin(reg);
    return reg;
  }();
  return r;
}

}  // namespace floe_fuzz
