// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems {

/// The MPI build's systems (a run on several ranks): one line each, in register_parallel.cpp.
/// The "mps" pipeline of register_builtin.cpp places them when the scene runs on several ranks.
void register_parallel(engine::SystemRegistry& registry);

}  // namespace systems
