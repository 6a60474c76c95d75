// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"

namespace systems {

/// Adds every built-in system and pipeline to `registry`.
void register_builtin(engine::SystemRegistry& registry);

}  // namespace systems
