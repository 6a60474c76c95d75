// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems {

/// Adds every built-in system and pipeline to `registry`.
void register_builtin(engine::SystemRegistry& registry);

/// A small 3D scene every built-in system can be built on (fluid, a tank, a gate, a floe, their
/// materials): what `floe describe <system>` reads a system's parameters against when no
/// scene is given.
const char* reference_scene();

}  // namespace systems
