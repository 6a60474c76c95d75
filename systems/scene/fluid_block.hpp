// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[fluid_block]]`: boxes of fluid particles on the lattice, particles at
/// min + (i + 1/2) l0, left out wherever a solid or a floe stands (built last, as the fill).
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <vector>

namespace systems::scene {

struct FluidBlock {
  engine::Vec3 min, max, velocity = engine::Vec3::Zero();
};

class FluidBlocks final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "fluid_block";
  Stage stage() const override { return Stage::Fill; }
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<FluidBlock> blocks;
};

/// The scene's fluid blocks (none when the registry has no such primitive).
const std::vector<FluidBlock>& fluid_blocks(const engine::SceneDescription& d);

}  // namespace systems::scene
