// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[floe]]` and `[[floe_array]]`: free rigid bodies (ice floes) made of particles. A
/// floe's shape (a registered FloeShape: cuboid, cylinder) lays its particles on the lattice of
/// the body frame; the shell are floe-wall particles, the inside floe-inner ones (paper Fig. 5).
/// Its mass comes from `density` or `mass`; its inertia tensor from its particles: each stands
/// for its cubic cell, so the sum is the exact inertia of the union of the cells. An array is
/// rows x columns of equal floes separated by gaps, as the experiment arranged them. A field
/// (`[[floe_field]]`) is `count` floes placed at random, seeded, of a size distribution.
#include "systems/scene/floe_shape.hpp"
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace systems::scene {

struct Floe {
  std::string label, material;
  std::string shape_name = "cuboid";               ///< the `shape` key: a registered FloeShape
  std::shared_ptr<const scene::FloeShape> shape;  ///< its size keys, read from the floe's table
  engine::Vec3 centre = engine::Vec3::Zero();
  engine::Vec3 rotation_deg = engine::Vec3::Zero();  ///< about x, then y, then z (fixed axes) [degrees]
  double density = 0.0, mass = 0.0;                  ///< one of them is given
  engine::Vec3 velocity = engine::Vec3::Zero(), angular_velocity = engine::Vec3::Zero();
  bool fixed = false;           ///< held in place: it feels the fluid but does not move
  bool towed = false;           ///< moved at `velocity` the whole run: it feels the fluid but does not respond
  bool floating = false;        ///< placed by `waterline`: it starts floating level at its draft
  bool from_array = false;      ///< declared by a [[floe_array]] (else a [[floe]])
  bool from_field = false;      ///< placed by a [[floe_field]]
  std::size_t table_index = 0;  ///< which one, for messages
  engine::Index body = -1;      ///< its body record (set when the particles are built)

  /// The floe's mass [kg] (3D; per metre of depth in 2D): `mass`, or `density` times the volume
  /// of its lattice's cells (particles x l0^dim). The one rule the body record, the draft and
  /// the sub-step's Eq. 33 check all use.
  double mass_at(double l0, int dim) const {
    return mass > 0.0 ? mass : density * cell_volume(l0, dim);
  }
  /// Its density [kg/m^3] on the lattice: `density`, or `mass` over its cells' volume.
  double density_at(double l0, int dim) const { return mass > 0.0 ? mass / cell_volume(l0, dim) : density; }

 private:
  double cell_volume(double l0, int dim) const { return shape->particle_count(l0, dim) * std::pow(l0, dim); }
};

class Floes final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "floe";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<Floe> floes;  ///< the [[floe]] tables, every floe of each [[floe_array]], then of each [[floe_field]]
};

/// The scene's floes (none when the registry has no such primitive).
const std::vector<Floe>& floes(const engine::SceneDescription& d);
/// The floe whose body record is `body`, or null.
const Floe* floe_of_body(const engine::SceneDescription& d, engine::Index body);

}  // namespace systems::scene
