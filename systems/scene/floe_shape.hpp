// SPDX-License-Identifier: MIT
#pragma once
/// @file The shape of a free rigid body on the lattice of its own frame: a plugin interface.
///
/// A `[[floe]]` (or `[[floe_array]]`) names its shape with `shape = "<name>"` (default
/// "cuboid"); the shape reads its own size keys from the same table and lays its particles on
/// the lattice of the body frame (z up at rotation 0). Everything else a floe is (label, mass,
/// material, placement, initial motion, the overlap checks, the inertia from its particles) is
/// the same for every shape (systems/scene/floe.*). A new shape is one file under
/// systems/shapes/ and one line in systems/register_builtin.cpp
/// (`shapes.add<shapes::Cylinder>("...")`, `shapes` being the registry's FloeShapes).
#include "engine/core/types.hpp"
#include "engine/scene/config.hpp"
#include "engine/system/system.hpp"

#include <fmt/format.h>

#include <functional>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace systems::scene {

using engine::Vec3;

/// Particle centres of a shape in the body frame, centred on their centroid, and which of them
/// form the shell (floe-wall particles: the ones the fluid and the other solids touch).
struct ShapeLattice {
  std::vector<Vec3> offset;
  std::vector<std::uint8_t> shell;
};

class FloeShape {
 public:
  virtual ~FloeShape() = default;
  /// The particles (built once per floe, when the scene's particles are built).
  virtual ShapeLattice lattice(double l0, int dim) const = 0;
  /// How many particles lattice() gives, without building it (the resource estimate, the Eq. 33
  /// check of the sub-step); and how many lie on its largest flat face (the contact of a whole
  /// face is the stiffest one a floe can make).
  virtual double particle_count(double l0, int dim) const = 0;
  virtual double largest_face_particles(double l0, int dim) const = 0;
  /// Edge lengths of the box around the lattice's cells (particles x l0 per axis; 0 along y in
  /// 2D) [m]: the height places a floe by its draft, x and y are the pitch of an array.
  virtual Vec3 extent(double l0, int dim) const = 0;
  /// True when a point of the body frame lies within `margin` (< l0) of the shape's particles,
  /// per axis: where the fluid lattice leaves a hole for the floe and floes overlap [m].
  virtual bool near(const Vec3& local, double margin, double l0, int dim) const = 0;
  /// The same shape with `n` particles along the horizontal axis `axis` (an array that must fit
  /// a reservoir); null when the shape cannot be shortened that way.
  virtual std::unique_ptr<FloeShape> with_particles_along(int axis, long n, double l0) const = 0;
  /// Particles along a horizontal axis (what with_particles_along shortens).
  virtual long particles_along(int axis, double l0) const = 0;
  /// One phrase for `floe check`: "0.0725 x 0.0725 x 0.0195 m on the lattice".
  virtual std::string describe(double l0, int dim) const = 0;
};

/// What a shape's reader gets: the floe's table (its size keys are read from it) and the scene.
struct FloeShapeArgs {
  engine::ConfigTable& table;
  const engine::SceneInfo& scene;
};

/// The registered floe shapes: an extension of the system registry
/// (`registry.extension<FloeShapes>()`), filled in systems/register_builtin.cpp. A shape class
/// has `kName` (the `shape` key's value) and a constructor taking `FloeShapeArgs&` that reads
/// the shape's own keys.
class FloeShapes {
 public:
  using Factory = std::function<std::unique_ptr<FloeShape>(FloeShapeArgs&)>;
  struct Entry {
    std::string name, doc;
    Factory factory;
  };
  template <class S>
  void add(std::string doc) {
    add(std::string(S::kName), std::move(doc), [](FloeShapeArgs& a) -> std::unique_ptr<FloeShape> { return std::make_unique<S>(a); });
  }
  void add(std::string name, std::string doc, Factory f) {
    for (const auto& e : entries_)
      if (e.name == name) throw std::logic_error("floe shape '" + name + "' registered twice");
    entries_.push_back({std::move(name), std::move(doc), std::move(f)});
  }
  /// Reads the shape `name` from `args.table`; an unknown name fails at the table's `shape` key,
  /// listing the registered shapes.
  std::unique_ptr<FloeShape> create(const std::string& name, FloeShapeArgs& args) const {
    for (const auto& e : entries_)
      if (e.name == name) return e.factory(args);
    std::string known;
    for (const auto& e : entries_) known += fmt::format("{}\"{}\" ({})", known.empty() ? "" : ", ", e.name, e.doc);
    args.table.fail("shape", fmt::format("unknown shape \"{}\"; accepted: {}", name, known));
  }
  const std::vector<Entry>& entries() const { return entries_; }
  /// The `shape` key's default: the first shape registered (systems/register_builtin.cpp).
  std::string default_name() const { return entries_.empty() ? std::string() : entries_.front().name; }
  /// The `shape` key's doc (`floe keys`), built from the registered shapes and their docs.
  std::string key_doc() const {
    std::string list;
    for (const auto& e : entries_) list += fmt::format("{}\"{}\": {}", list.empty() ? "" : "; ", e.name, e.doc);
    return fmt::format("shape of the floe, one of the registered floe shapes, each reading its own size keys ({})", list);
  }

 private:
  std::vector<Entry> entries_;
};

}  // namespace systems::scene
