// SPDX-License-Identifier: MIT
#include "systems/scene/structure.hpp"

#include "engine/registry/registry.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/scene/history_rows.hpp"
#include "systems/scene/lattice.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace systems::scene {

using engine::ConfigTable;
using engine::Mat3;

void Structures::read(ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) {
  const int dim = d.info.dimension;
  static const FloeShapes no_shapes;
  const FloeShapes* registered = registry.find_extension<FloeShapes>();
  const FloeShapes& shapes = registered ? *registered : no_shapes;
  for (auto& t : root.tables("structure", "fixed or prescribed-motion solids of a registered `shape` whose loads are "
                                          "recorded (a pier, a pile, a box): structures.csv")) {
    Structure s;
    s.label = engine::checked_name(
        t, "label", t.get_string("label", fmt::format("structure{}", structures.size()), "name of the structure (its columns in structures.csv)"));
    for (const auto& o : structures)
      if (o.label == s.label)
        t.fail("label", fmt::format("'{}' is the label of another structure already: every structure needs its own (its "
                                    "columns in structures.csv and its observables are named by it)",
                                    s.label));
    s.shape_name = t.get_string("shape", shapes.default_name(),
                                "shape of the structure, one of the registered floe shapes, each reading its own size keys "
                                "(\"cylinder\": a vertical pier, radius and height; \"cuboid\": a box, size)");
    FloeShapeArgs shape_args{t, d.info};
    s.shape = shapes.create(s.shape_name, shape_args);
    s.centre = t.require_vector("centre", dim, "centre of the structure's cells [m]: a pier standing on the bed has its "
                                               "centre half its height above the bed; moments are taken about it");
    s.rotation_deg = t.get_vector("rotation_deg", 3, Vec3::Zero(), "rotation about x, then y, then z (fixed axes) [deg]");
    if (dim == 2 && (s.rotation_deg.x() != 0.0 || s.rotation_deg.z() != 0.0))
      t.fail("rotation_deg", "a 2D structure can only turn about y: give [0, angle, 0]");
    s.material = t.get_string("material", "", "name of its [material.<name>] table (needed when floes can touch it)");
    const bool fixed = t.get_bool("fixed", true, "true: it stays where it is placed; false: it moves by its velocity_history or "
                                                 "position_history (a pile in a towing tank)");
    s.history = read_solid_history(t, dim, "the structure starts at its centre; move the centre instead");
    if (fixed && s.moves())
      t.fail("fixed", "a fixed structure has no motion history: give fixed = false with the history, or leave the history out");
    if (!fixed && !s.moves())
      t.fail("fixed", "a structure that is not fixed moves by a velocity_history or position_history: give one");
    s.table_index = structures.size();
    structures.push_back(std::move(s));
  }
}

double Structures::particle_count(const engine::SceneInfo& scene) const {
  double count = 0.0;
  for (const auto& s : structures) count += s.shape->particle_count(scene.spacing, scene.dimension);
  return count;
}

void Structures::build(engine::SceneLayout& layout) {
  auto& d = layout.description;
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  auto tables = layout.root.tables("structure", "");
  const std::size_t solids_before = layout.obstacles.size();  // what a structure must clear
  for (auto& s : structures) {
    auto& table = tables[s.table_index];
    const Vec3 extent = s.shape->extent(l0, dim);
    for (int a = 0; a < 3; ++a)
      if (!(dim == 2 && a == 1) && std::lround(extent[a] / l0) < 3)
        table.fail("shape", fmt::format("structure '{}' (shape \"{}\") is only {} particle(s) across along {} at l0 = {} m; "
                                        "a structure needs at least 3 (a wall shell around inner particles)",
                                        s.label, s.shape_name, std::lround(extent[a] / l0), "xyz"[a], l0));
    s.body = static_cast<engine::Index>(layout.bodies.bodies.size());
    engine::Body b;
    b.label = s.label;
    b.material = s.material;
    b.motion = s.moves() ? engine::BodyMotion::Prescribed : engine::BodyMotion::Fixed;
    b.history = s.history;
    b.orientation = rotation_from_degrees(s.rotation_deg);
    const Mat3 rot = b.orientation.toRotationMatrix();
    b.com = s.centre;
    const Vec3 u = s.moves() ? s.history.velocity(0.0) : Vec3::Zero();
    const ShapeLattice lattice = s.shape->lattice(l0, dim);
    const std::size_t first_point = layout.solid.size();
    for (std::size_t k = 0; k < lattice.offset.size(); ++k) {
      const Vec3& o = lattice.offset[k];
      layout.solid.push_back({s.centre + rot * o, u, lattice.shell[k] ? ParticleKind::FloeWall : ParticleKind::FloeInner, s.body});
      layout.solid.back().offset = o;
    }
    // It stands in a tank's interior, clear of the solids laid before it (boxes, paddles, other
    // structures): the wall layers are where the fluid's boundary is, not a place for a pier.
    for (std::size_t pi = first_point; pi < layout.solid.size(); ++pi) {
      const Vec3& r = layout.solid[pi].r;
      for (std::size_t oi = 0; oi < solids_before; ++oi)
        if (layout.obstacles[oi].covers(r))
          table.fail("centre", fmt::format("structure '{}' overlaps {} at ({:.4g}, {:.4g}, {:.4g}) m (particles closer than "
                                           "{:.2g} l0); move it clear",
                                           s.label, layout.obstacles[oi].what, r.x(), r.y(), r.z(), kOverlapFraction));
      bool inside_some = layout.interiors.empty();
      for (const auto& k : layout.interiors) inside_some = inside_some || in_interior(k, r, l0, dim);
      if (!inside_some)
        table.fail("centre", fmt::format("structure '{}' reaches outside every tank's interior at ({:.4g}, {:.4g}, {:.4g}) m "
                                         "(into the wall layers or beyond); a structure stands inside a tank",
                                         s.label, r.x(), r.y(), r.z()));
    }
    std::string motion;
    if (s.moves())
      motion = fmt::format(", moving with a {} history from {} s to {} s",
                           s.history.kind() == engine::MotionHistory::Kind::Velocity ? "velocity" : "position",
                           s.history.t_first(), s.history.t_last());
    d.notes.push_back(fmt::format("structure '{}': {} on the lattice, {} particles{}", s.label, s.shape->describe(l0, dim),
                                  lattice.offset.size(), motion));
    const Vec3 centre = s.centre;
    const auto shape = s.shape;
    layout.obstacles.push_back({fmt::format("structure '{}'", s.label), [centre, rot, shape, l0, dim](const Vec3& r) {
                                  return shape->near(rot.transpose() * (r - centre), kOverlapFraction * l0, l0, dim);
                                }});
    layout.add_body(std::move(b), fmt::format("structure '{}'", s.label));
  }
}

const std::vector<Structure>& structures(const engine::SceneDescription& d) {
  static const std::vector<Structure> none;
  const auto* p = d.find<Structures>();
  return p ? p->structures : none;
}

}  // namespace systems::scene
