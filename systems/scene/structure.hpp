// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[structure]]`: a fixed (or prescribed-motion) solid of a registered shape — a bridge
/// pier (`shape = "cylinder"`), a box, one pile of a row — whose loads are measured. It is laid
/// like a held floe: the shape's shell are floe-wall particles, its inside floe-inner ones, so
/// the fluid sees it as it sees a floe held in place (its wall particles' pressure is solved),
/// and the floes hit it as they hit any fixed solid (dem/contact_force). What it adds over a
/// held floe is the record of its load: couple/structure_loads writes, every step, the force
/// and moment it takes from the water (couple/pressure_force's face sum, Eq. 30) and from the
/// floes' contacts (Eqs. 19-27, the reaction of every pair, summed over the DEM sub-steps) to
/// DIR/structures.csv. Moments are about the structure's centre (`centre`).
#include "systems/scene/floe_shape.hpp"
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"
#include "engine/store/motion_history.hpp"

#include <memory>
#include <string>
#include <vector>

namespace systems::scene {

struct Structure {
  std::string label, material;
  std::string shape_name;
  std::shared_ptr<const scene::FloeShape> shape;
  engine::Vec3 centre = engine::Vec3::Zero();        ///< centre of its lattice's cells [m]; moments are about it
  engine::Vec3 rotation_deg = engine::Vec3::Zero();  ///< about x, then y, then z (fixed axes) [degrees]
  engine::MotionHistory history;                     ///< empty: fixed
  std::size_t table_index = 0;
  engine::Index body = -1;  ///< its body record (set when the particles are built)
  bool moves() const { return !history.empty(); }
};

class Structures final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "structure";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<Structure> structures;
};

/// The scene's structures (none when the registry has no such primitive).
const std::vector<Structure>& structures(const engine::SceneDescription& d);

}  // namespace systems::scene
