// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[solid_box]]`: a solid box (an obstacle, a gate): its outer layer is wall, its inside
/// dummy. It is one body, fixed or moving with a prescribed velocity (a constant one between
/// motion_start and motion_end, or a velocity or position history).
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <string>
#include <vector>

namespace systems::scene {

struct SolidBox {
  std::string label;
  engine::Vec3 min, max;
  int min_layers = 3;
  engine::Vec3 velocity = engine::Vec3::Zero();
  double motion_start = 0.0, motion_end = 0.0;
  engine::MotionHistory history;  ///< velocity_history / position_history (then velocity is zero)
  std::string material;           ///< name of a [material.<name>] table (needed when floes touch it)
  engine::Index body = -1;        ///< its body record (set when the particles are built)
  bool moves() const { return velocity.squaredNorm() > 0.0 || !history.empty(); }
};

class SolidBoxes final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "solid_box";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<SolidBox> boxes;
};

/// The scene's solid boxes (none when the registry has no such primitive).
const std::vector<SolidBox>& solid_boxes(const engine::SceneDescription& d);
/// True when a solid box moves, a floe is towed or a wavemaker stands in the tank (the scene
/// needs motion/prescribed).
bool has_moving_solids(const engine::SceneDescription& d);

}  // namespace systems::scene
