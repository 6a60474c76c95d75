// SPDX-License-Identifier: MIT
#pragma once
/// @file Scene primitives: the pieces of a scene's geometry, as plugins.
///
/// Each primitive owns one or more arrays of tables of a scene file (`[[tank]]`,
/// `[[fluid_block]]`, `[[floe]]` and `[[floe_array]]`, ...), reads them, estimates its particles
/// before anything is allocated, and lays its particles (and the body records they belong to)
/// on the scene's lattice. The engine calls every registered primitive in registration order,
/// first to read, then to build: the solids first, the fill (fluid) last, so that the fill can
/// leave room for every solid. A new primitive (a sloped bed, a wedge) is one file under
/// systems/scene/ and one line in systems/register_builtin.cpp
/// (`r.add_primitive<scene::Tanks>("...")`).
#include "engine/core/types.hpp"
#include "engine/scene/config.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/particle_kind.hpp"
#include "engine/system/system.hpp"

#include <functional>
#include <string>
#include <vector>

namespace engine {

struct SceneDescription;
class SystemRegistry;

/// One particle as a primitive lays it: position, velocity, kind, owning body (-1: none) and,
/// for a free body, its place in the body frame.
struct ScenePoint {
  template <ParticleKindEnum K>
  ScenePoint(const Vec3& position, const Vec3& velocity, K k, Index owner)
      : r(position), u(velocity), kind(kind_number(k)), body(owner) {}
  Vec3 r;
  Vec3 u;
  std::size_t kind;  ///< a kind number (the systems' ParticleKind)
  Index body;
  Vec3 offset = Vec3::Zero();
};

/// What the primitives share while the particles are laid out.
struct SceneLayout {
  SceneDescription& description;
  BodyStore& bodies;
  ConfigTable& root;
  /// Particles of solids (in body order) and of the fluid; the store lays them out kind by
  /// kind, each kind in the order laid here.
  std::vector<ScenePoint> solid, fluid;
  /// The interior of a container (a tank): where the fluid and the free bodies must start.
  struct Interior {
    std::string label;
    Vec3 min, max;
    bool open_top = true;
    double wall_thickness = 0.0;  ///< the boundary layers around it [m] (none above an open top)
  };
  std::vector<Interior> interiors;
  /// A region no fluid particle may start in and no later solid may overlap (a solid box, a
  /// floe); `what` names it in messages ("solid box 'gate'").
  struct Obstacle {
    std::string what;
    std::function<bool(const Vec3&)> covers;
  };
  std::vector<Obstacle> obstacles;
  /// Adds a body record (and its entry in description.bodies: `what` names it in messages,
  /// "tank 'tank0'"); returns its index, the `body` of its particles.
  Index add_body(Body b, std::string what);
};

class ScenePrimitive {
 public:
  /// When build() runs: solids first (in registration order), then the fill.
  enum class Stage { Solid, Fill };
  virtual ~ScenePrimitive() = default;
  virtual Stage stage() const { return Stage::Solid; }
  /// Reads the primitive's tables from the scene's root (notes for `floe check` go to
  /// `d.notes`); earlier primitives of the registration order are already read.
  virtual void read(ConfigTable& root, SceneDescription& d, const SystemRegistry& registry) = 0;
  /// Particles build() will lay, from the lattice counts alone (the resource estimate).
  virtual double particle_count(const SceneInfo& scene) const = 0;
  virtual void build(SceneLayout& layout) = 0;
};

}  // namespace engine
