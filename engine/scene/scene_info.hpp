// SPDX-License-Identifier: MIT
#pragma once
/// @file What every system may know about the scene: its name, dimension, l0, domain, gravity and
/// the processes it runs on. Fixed when the scene is loaded (engine/scene/scene.hpp fills it);
/// StepContext::scene() and SystemArgs hand it out read-only.
#include "engine/core/types.hpp"

#include <string>

namespace engine {

/// What every system may know about the scene (read-only, fixed for the run).
struct SceneInfo {
  std::string name, file;
  int dimension = 3;
  double spacing = 0.0;  ///< l0 [m]
  Vec3 domain_min = Vec3::Zero(), domain_max = Vec3::Zero();
  Vec3 gravity = Vec3::Zero();  ///< [m/s^2]
  /// Processes the run's particles are decomposed over (1: one process holds them all).
  int ranks = 1;
};

}  // namespace engine
