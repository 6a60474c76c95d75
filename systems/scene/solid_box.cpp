// SPDX-License-Identifier: MIT
#include "systems/scene/solid_box.hpp"

#include "systems/scene/floe.hpp"
#include "systems/scene/structure.hpp"
#include "systems/scene/wavemaker.hpp"

#include "systems/scene/history_rows.hpp"
#include "systems/scene/lattice.hpp"

namespace systems::scene {

using engine::Bounds;

namespace {
/// `velocity_history` or `position_history` of a [[solid_box]] (history_rows.hpp), refused
/// beside the constant-velocity keys.
void read_motion_history(engine::ConfigTable& t, SolidBox& s, int dim) {
  s.history = read_solid_history(t, dim, "the box starts where min and max put it; move them instead");
  if (s.history.empty()) return;
  const char* key = t.has("velocity_history") ? "velocity_history" : "position_history";
  for (const char* legacy : {"velocity", "motion_start", "motion_end", "travel"})
    if (t.has(legacy))
      t.fail(key, fmt::format("comes with {}: give either velocity (with motion_start, motion_end) or a history", legacy));
}
}  // namespace

void SolidBoxes::read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) {
  const int dim = d.info.dimension;
  for (auto& t : root.tables("solid_box", "solid boxes (obstacles, gates)")) {
    SolidBox s;
    s.label = engine::checked_name(t, "label", t.get_string("label", fmt::format("solid{}", boxes.size()), "name of the solid"));
    s.min = t.require_vector("min", dim, "lower corner [m]");
    s.max = t.require_vector("max", dim, "upper corner [m]");
    check_box(t, s.min, s.max, dim);
    s.min_layers = static_cast<int>(t.get_int("min_layers", 3, Bounds::closed(1, 10),
                                              "fewest particle layers across (3: wall, dummy, wall)"));
    s.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "prescribed velocity [m/s] (default: fixed)");
    s.motion_start = t.get_real("motion_start", 0.0, Bounds::non_negative(), "time the motion starts [s]");
    s.motion_end = t.get_real("motion_end", d.end_time, Bounds::non_negative(), "time the motion stops [s]");
    if (s.motion_end < s.motion_start) t.fail("motion_end", "must not be before motion_start");
    // A gate lifted until it clears the tank is a distance, not a time: with `travel` the motion
    // ends when the box has moved that far, so a gate whose speed an ensemble scales still clears.
    if (const auto travel = t.optional_real("travel", Bounds::open_closed(0.0, 1e6),
                                            "distance the box moves before it stops [m] (instead of motion_end: the "
                                            "motion ends at motion_start + travel / |velocity|)")) {
      if (t.has("motion_end")) t.fail("travel", "give one of travel and motion_end");
      if (s.velocity.norm() == 0.0) t.fail("travel", "needs a velocity: a box at rest travels nowhere");
      s.motion_end = s.motion_start + *travel / s.velocity.norm();
    }
    read_motion_history(t, s, dim);
    s.material = t.get_string("material", "", "name of its [material.<name>] table (rigid-body contact)");
    boxes.push_back(s);
  }
}

double SolidBoxes::particle_count(const engine::SceneInfo& scene) const {
  double count = 0.0;
  for (const auto& b : boxes) count += box_cells(b.min, b.max, scene.spacing, scene.dimension);
  return count;
}

void SolidBoxes::build(engine::SceneLayout& layout) {
  const int dim = layout.description.info.dimension;
  const double l0 = layout.description.info.spacing;
  auto tables = layout.root.tables("solid_box", "");
  for (std::size_t si = 0; si < boxes.size(); ++si) {
    SolidBox& s = boxes[si];
    s.body = static_cast<engine::Index>(layout.bodies.bodies.size());  // added below, once its particles are known
    engine::Body b;
    b.label = s.label;
    b.material = s.material;
    if (s.velocity.squaredNorm() > 0.0) {
      b.motion = engine::BodyMotion::Prescribed;
      b.prescribed.push_back({s.motion_start, s.motion_end, s.velocity});
    } else if (!s.history.empty()) {
      b.motion = engine::BodyMotion::Prescribed;
      b.history = s.history;
    }
    const auto n = lattice_counts(tables[si], "max", s.max - s.min, l0, dim, s.min_layers);
    std::string motion;
    if (!b.history.empty())
      motion = fmt::format(", moving with a {} history from {} s to {} s",
                           b.history.kind() == engine::MotionHistory::Kind::Velocity ? "velocity" : "position",
                           b.history.t_first(), b.history.t_last());
    else if (b.motion == engine::BodyMotion::Prescribed)
      motion = fmt::format(", moving at ({:.3g}, {:.3g}, {:.3g}) m/s from {} s to {} s", s.velocity.x(), s.velocity.y(),
                           s.velocity.z(), s.motion_start, s.motion_end);
    layout.description.notes.push_back(fmt::format("solid '{}': {:.4g} x {:.4g} x {:.4g} m on the lattice{}", s.label,
                                                   static_cast<double>(n[0]) * l0,
                                                   dim == 2 ? 0.0 : static_cast<double>(n[1]) * l0,
                                                   static_cast<double>(n[2]) * l0, motion));
    const Vec3 u = b.motion == engine::BodyMotion::Prescribed ? b.prescribed_velocity(0.0) : Vec3::Zero();
    lay_solid_block(layout, s.min, n, l0, dim, u, s.body, fmt::format("solid box '{}'", s.label));
    layout.add_body(std::move(b), fmt::format("solid_box '{}'", s.label));
  }
}

const std::vector<SolidBox>& solid_boxes(const engine::SceneDescription& d) {
  static const std::vector<SolidBox> none;
  const auto* p = d.find<SolidBoxes>();
  return p ? p->boxes : none;
}

bool has_moving_solids(const engine::SceneDescription& d) {
  for (const auto& s : solid_boxes(d))
    if (s.moves()) return true;
  for (const auto& f : floes(d))
    if (f.towed) return true;
  for (const auto& s : structures(d))
    if (s.moves()) return true;
  return !wavemakers(d).empty();
}

}  // namespace systems::scene
