// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[damping_zone]]`: a slab across the tank, between two planes x = x_start and x = x_end,
/// where the water's velocity is relaxed towards rest (waves/damping_zone), an absorbing beach
/// at the end of a wave flume. It lays no particles.
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <vector>

namespace systems::scene {

struct DampingZone {
  double x_start = 0.0;   ///< where the damping starts (zero strength) [m]
  double x_end = 0.0;     ///< where it reaches full strength, and stays so beyond [m]
  double strength = 0.0;  ///< sigma_max [1/s]
  /// The relaxation rate at x [1/s]: sigma_max s^2, s = (x - x_start) / (x_end - x_start) in [0, 1].
  double rate(double x) const {
    const double s = (x - x_start) / (x_end - x_start);
    return s <= 0.0 ? 0.0 : strength * (s >= 1.0 ? 1.0 : s * s);
  }
};

class DampingZones final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "damping_zone";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo&) const override { return 0.0; }
  void build(engine::SceneLayout&) override {}

  std::vector<DampingZone> zones;
};

/// The scene's damping zones (none when the registry has no such primitive).
const std::vector<DampingZone>& damping_zones(const engine::SceneDescription& d);

}  // namespace systems::scene
