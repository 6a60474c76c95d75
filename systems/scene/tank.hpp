// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[tank]]`: an open or closed box of boundary layers around an interior; one wall layer
/// (or `wall_layers`) touches the interior, dummy layers lie behind it (paper §4.3). Each tank
/// is one fixed body (its material is what a floe touching it feels).
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <string>
#include <vector>

namespace systems::scene {

struct Tank {
  std::string label;
  engine::Vec3 min, max;  ///< interior
  int wall_layers = 1, dummy_layers = 2;
  bool open_top = true;
  std::string material;  ///< name of a [material.<name>] table (needed when floes touch it)
  engine::Index body = -1;  ///< its body record (set when the particles are built)
};

class Tanks final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "tank";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<Tank> tanks;
};

/// The scene's tanks (none when the registry has no such primitive).
const std::vector<Tank>& tanks(const engine::SceneDescription& d);

}  // namespace systems::scene
