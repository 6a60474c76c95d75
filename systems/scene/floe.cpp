// SPDX-License-Identifier: MIT
#include "systems/scene/floe.hpp"

#include "engine/ensemble/random.hpp"
#include "engine/registry/registry.hpp"
#include "systems/scene/fluid_block.hpp"
#include "systems/scene/solid_box.hpp"
#include "systems/scene/structure.hpp"
#include "systems/scene/tank.hpp"
#include "systems/common/material.hpp"
#include "systems/scene/lattice.hpp"
#include "systems/common/kernel.hpp"
#include "systems/components/particle_kind.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace systems::scene {

using engine::Bounds;
using engine::ConfigTable;
using engine::Mat3;

void Floes::read(ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) {
  const int dim = d.info.dimension;
  const auto& blocks = fluid_blocks(d);
  static const FloeShapes no_shapes;
  const FloeShapes* registered = registry.find_extension<FloeShapes>();
  const FloeShapes& shapes = registered ? *registered : no_shapes;
  // What a floe and an array of floes share: shape, mass, material, initial motion.
  auto read_floe_body = [&](ConfigTable& t, Floe& f) {
    f.shape_name = t.get_string("shape", shapes.default_name(), shapes.key_doc());
    FloeShapeArgs shape_args{t, d.info};
    f.shape = shapes.create(f.shape_name, shape_args);
    const auto density = t.optional_real("density", Bounds::open_closed(0.0, 1e5), "density of the floe [kg/m^3] (up to 1e5)");
    const auto mass = t.optional_real("mass", Bounds::open_closed(0.0, 1e12),
                                    "mass of one floe [kg] (3D; per metre of depth in 2D; up to 1e12)");
    if (density.has_value() == mass.has_value()) t.fail("density", "give exactly one of density and mass");
    f.density = density.value_or(0.0), f.mass = mass.value_or(0.0);
    f.material = t.require_string("material", "name of its [material.<name>] table");
    f.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "initial velocity of the centre of mass [m/s]");
    if (f.velocity.norm() > kFastestStart)
      t.fail("velocity", fmt::format("|u| = {:.4g} m/s; accepted: at most {} m/s (an initial velocity of a floe)", f.velocity.norm(),
                                     kFastestStart));
    f.angular_velocity = t.get_vector("angular_velocity", 3, Vec3::Zero(), "initial angular velocity [rad/s]");
    if (dim == 2 && (f.angular_velocity.x() != 0.0 || f.angular_velocity.z() != 0.0))
      t.fail("angular_velocity", "a 2D floe can only turn about y: give [0, w, 0]");
  };
  // Where a floe starts: `centre` (dim components), or, with `waterline`, the
  // horizontal position only, the height following from floating at that draft. The bottom is
  // put on the nearest plane of the fluid lattice (k l0 above the lowest fluid block), so the
  // water under the floe is packed like the water around it and the floe starts without a gap.
  const double l0 = d.info.spacing;
  auto read_centre = [&](ConfigTable& t, const Floe& f) -> Vec3 {
    const auto waterline = t.optional_real("waterline", {}, "z of the still-water surface the floe floats in at t = 0 [m]; "
                                                            "with it, `centre` gives the horizontal position only");
    if (!waterline) return t.require_vector("centre", dim, "centre of the floe (its centre of mass) [m]");
    // Archimedes: a level floe floats with the fraction rho_s / rho_f of its height under water.
    // The floe's density is given once (`density`, or `mass` over its lattice volume); the draft
    // follows from it and the water's `[fluid] density`, read with the MPS systems' default.
    const double water = common::read_fluid_density(root);
    const double solid = f.density_at(l0, dim);
    const double archimedes = solid / water;
    if (!(archimedes < 1.0))
      t.fail(f.mass > 0.0 ? "mass" : "density",
             fmt::format("a floe of density {:.6g} kg/m^3 does not float in water of {:.6g} kg/m^3 ([fluid] density); "
                         "`waterline` places floating floes only (give `centre` instead)", solid, water));
    const auto given = t.optional_real("draft_ratio", Bounds::open_closed(0.0, 1.0),
                                       "fraction of the floe's height below the waterline at t = 0; it follows from the "
                                       "densities (rho_s / rho_f, Archimedes), so leave it out; if given it must agree to 1e-3");
    if (given && std::abs(*given - archimedes) > 1e-3)
      t.fail("draft_ratio", fmt::format("{:.6g} disagrees with the floe's density over the water's, {:.6g} / {:.6g} = {:.6g} "
                                        "(Archimedes); leave draft_ratio out, or change `{}`",
                                        *given, solid, water, archimedes, f.mass > 0.0 ? "mass" : "density"));
    const double ratio = archimedes;
    const auto c = t.get_real_list("centre", {}, {}, "horizontal position of the centre [m] (x, y; x in 2D)");
    if (c.size() != engine::as_size(dim - 1))
      t.fail("centre", fmt::format("with `waterline` give the horizontal position only: {} number{}", dim - 1, dim == 2 ? "" : "s"));
    const double height = f.shape->extent(l0, dim).z();
    double bottom = *waterline - ratio * height;
    if (!blocks.empty()) {
      double z0 = blocks.front().min.z();
      for (const auto& b : blocks) z0 = std::min(z0, b.min.z());
      bottom = z0 + std::round((bottom - z0) / l0) * l0;
    }
    const Vec3 centre(c[0], dim == 2 ? 0.0 : c[1], bottom + 0.5 * height);
    d.notes.push_back(fmt::format("{}: bottom at z = {:.5g} m, draft {:.4g} m (Archimedes {:.4g} m; the bottom sits on the "
                                  "fluid lattice)",
                                  t.path(), bottom, *waterline - bottom, ratio * height));
    return centre;
  };
  for (auto& t : root.tables("floe", "free rigid bodies made of particles, of a registered `shape` (ice floes)")) {
    Floe f;
    f.label = engine::checked_name(t, "label", t.get_string("label", fmt::format("floe{}", floes.size()), "name of the floe (output column `label`)"));
    for (const auto& o : floes)
      if (o.label == f.label)
        t.fail("label", fmt::format("'{}' is the label of another floe already: every floe needs its own (its output columns "
                                    "and observables are named by it)",
                                    f.label));
    read_floe_body(t, f);
    f.centre = read_centre(t, f);
    f.floating = t.has("waterline");
    f.rotation_deg = t.get_vector("rotation_deg", 3, Vec3::Zero(), "rotation about x, then y, then z (fixed axes) [deg]");
    if (dim == 2 && (f.rotation_deg.x() != 0.0 || f.rotation_deg.z() != 0.0))
      t.fail("rotation_deg", "a 2D floe can only turn about y: give [0, angle, 0]");
    if (t.has("waterline") && f.rotation_deg != Vec3::Zero())
      t.fail("rotation_deg", "a floe placed by `waterline` floats level: leave rotation_deg out or give `centre` in full");
    f.fixed = t.get_bool("fixed", false, "hold the floe in place: the fluid's force on it is computed, it does not move");
    f.towed = t.get_bool("towed", false, "move the floe at its `velocity` the whole run, as a towing carriage would: the "
                                         "fluid's force on it is computed (floe_force_x), it does not respond to it");
    if (f.towed && f.fixed) t.fail("towed", "a floe is either held (fixed = true) or towed, not both");
    if (f.towed && f.velocity == Vec3::Zero())
      t.fail("towed", "a towed floe moves at its `velocity`: give a non-zero velocity (or hold it with fixed = true)");
    if (f.towed && f.angular_velocity != Vec3::Zero())
      t.fail("angular_velocity", "a towed floe translates at its `velocity` without turning: leave angular_velocity out");
    f.from_array = false, f.table_index = floes.size();
    floes.push_back(f);
  }
  // Rows (across, y) x columns (along, x) of equal floes with equal gaps, as in the experiment.
  // The spacing of the centres is the floe's size *on the lattice* plus the gap, so the gap
  // survives the rounding of the size to whole particles at any l0. Labels: a letter per row
  // (A at the smallest y), a number per column (1 at the smallest x, the most upstream).
  std::size_t array_index = 0;
  for (auto& t : root.tables("floe_array", "rows x columns of equal floes separated by gaps (the experiment's arrays)")) {
    Floe f;
    read_floe_body(t, f);
    const long rows = t.get_int("rows", 1, Bounds::closed(1, 26), "floes across the tank (y), labelled A, B, ...");
    const long cols = t.get_int("columns", 1, Bounds::closed(1, 1000), "floes along the tank (x), numbered 1, 2, ...");
    if (dim == 2 && rows != 1) t.fail("rows", "a 2D array has one row");
    const std::string first_row = t.get_string("first_row", "A", "letter of the first row (a 2D section through the "
                                                                  "middle row of a 3D array: \"B\")");
    if (first_row.size() != 1 || first_row[0] < 'A' || first_row[0] + rows - 1 > 'Z')
      t.fail("first_row", "one capital letter, leaving a letter for every row");
    const double gap = t.require_real("gap", Bounds::positive(), "clear gap between neighbouring floes [m]");
    const double gap_y = t.get_real("gap_across", gap, Bounds::positive(), "gap between rows if it differs [m]");
    const std::string prefix = t.get_string("label_prefix", "", "text put before every label (e.g. \"ice_\")");
    if (!prefix.empty()) engine::checked_name(t, "label_prefix", prefix);
    // The floes' edges are whole particles; where rounding would make the array longer than the
    // region it must fit in (the reservoir), each floe loses particles along that axis.
    auto fit_axis = [&](const char* key, int axis, long count, double gap_here) {
      long n = f.shape->particles_along(axis, l0);
      const auto range = t.get_real_list(key, {}, {}, "the array must fit between these two coordinates [m] (the "
                                                      "reservoir); floes lose particles along this axis until it does");
      if (range.empty()) return n;
      if (range.size() != 2 || !(range[1] > range[0])) t.fail(key, "two coordinates, the lower first");
      if (!f.shape->with_particles_along(axis, n, l0))
        t.fail(key, fmt::format("shape \"{}\" cannot be shortened along {} to fit (its own keys fix its particles there); "
                                "leave `{}` out and give a size that fits",
                                f.shape_name, "xyz"[axis], key));
      const double room = range[1] - range[0] - static_cast<double>(count - 1) * gap_here;
      const long n0 = n;
      while (n > 3 && static_cast<double>(count * n) * l0 > room) --n;
      if (n != n0)
        d.notes.push_back(fmt::format("{}: floes {} particles ({:.4g} m) along {} instead of {}, to fit `{}`", t.path(), n,
                                      static_cast<double>(n) * l0, "xyz"[axis], n0, key));
      return n;
    };
    for (int axis = 0; axis < dim - 1; ++axis) {
      const long n = fit_axis(axis == 0 ? "fit_x" : "fit_y", axis, axis == 0 ? cols : rows, axis == 0 ? gap : gap_y);
      if (n != f.shape->particles_along(axis, l0)) f.shape = f.shape->with_particles_along(axis, n, l0);
    }
    const Vec3 centre = read_centre(t, f);
    f.floating = t.has("waterline");
    const Vec3 footprint = f.shape->extent(l0, dim);
    const double pitch_x = footprint.x() + gap, pitch_y = dim == 2 ? 0.0 : footprint.y() + gap_y;
    // Per-floe shifts from the even spacing (the experiment's hand-placed blocks; ensembles vary
    // them): one row per floe in label order A1, A2, ..., B1, ...
    const auto offsets = t.get_rows("offsets", dim == 2 ? 1 : 2, dim == 2 ? "dx" : "dx, dy",
                                    "shift of each floe from the even spacing [m], one row per floe in label order "
                                    "(A1, A2, ..., B1, ...); floes must still not touch");
    if (!offsets.empty() && offsets.size() != engine::as_size(rows * cols))
      t.fail("offsets", fmt::format("has {} rows; the array has {} x {} = {} floes, one row each", offsets.size(), rows, cols,
                                    rows * cols));
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < cols; ++c) {
        Floe g = f;
        g.label = prefix + std::string(1, static_cast<char>(first_row[0] + r)) + std::to_string(c + 1);
        g.centre = centre + Vec3((static_cast<double>(c) - 0.5 * static_cast<double>(cols - 1)) * pitch_x,
                                 (static_cast<double>(r) - 0.5 * static_cast<double>(rows - 1)) * pitch_y, 0.0);
        if (!offsets.empty()) {
          const auto& o = offsets[engine::as_size(r * cols + c)];
          g.centre += Vec3(o[0], dim == 2 ? 0.0 : o[1], 0.0);
        }
        for (const auto& o : floes)
          if (o.label == g.label) t.fail("label_prefix", fmt::format("floe label '{}' is used twice; give a label_prefix", g.label));
        g.from_array = true, g.table_index = array_index;
        floes.push_back(g);
      }
    ++array_index;
  }
  // A field of floes placed at random (an ice run): `count` floes of the shape's size or smaller
  // (plan edge uniform in [length_min, size x], square in plan; thickness uniform in
  // [thickness_min, size z]; whole particles), centres uniform in the region, optionally turned
  // about z, none within `min_gap` of another (their circumscribed circles, so any turn is
  // clear) nor of the region's edge. Seeded: the same seed gives the same field on any machine
  // (SplitMix64, engine/ensemble/random.hpp). Labels <label_prefix><n>, n from 1.
  std::size_t field_index = 0;
  for (auto& t : root.tables("floe_field", "floes placed at random, non-overlapping, seeded, of a size and thickness "
                                           "distribution (an ice run)")) {
    Floe f;
    read_floe_body(t, f);
    if (f.shape_name != "cuboid") t.fail("shape", "a floe field places cuboid floes (their plan and thickness vary)");
    if (!t.has("count")) t.fail("count", "missing: the number of floes to place (1 to 100,000)");
    const long count = t.get_int("count", 1, Bounds::closed(1, 100000), "number of floes to place (up to 100,000)");
    const auto lo = t.get_real_list("region_min", {}, {}, "lower corner of the region the floes' footprints lie in [m] (x, y; x in 2D)");
    const auto hi = t.get_real_list("region_max", {}, {}, "upper corner of that region [m]");
    const std::size_t horizontal = engine::as_size(dim - 1);
    if (lo.size() != horizontal) t.fail("region_min", fmt::format("{} number{} (the horizontal corner)", horizontal, dim == 2 ? "" : "s"));
    if (hi.size() != horizontal) t.fail("region_max", fmt::format("{} number{} (the horizontal corner)", horizontal, dim == 2 ? "" : "s"));
    for (std::size_t a = 0; a < horizontal; ++a)
      if (!(hi[a] > lo[a])) t.fail("region_max", "must lie above region_min along every axis");
    const Vec3 largest = f.shape->extent(l0, dim);
    const double length_min = t.get_real("length_min", largest.x(), Bounds::positive(),
                                         "smallest plan edge [m] (each floe's edge is drawn uniformly up to size x)");
    const double thickness_min = t.get_real("thickness_min", largest.z(), Bounds::positive(),
                                            "smallest thickness [m] (drawn uniformly up to size z)");
    if (length_min > largest.x() + 1e-12) t.fail("length_min", fmt::format("exceeds size x = {} m (on the lattice)", largest.x()));
    if (thickness_min > largest.z() + 1e-12) t.fail("thickness_min", fmt::format("exceeds size z = {} m (on the lattice)", largest.z()));
    if (std::lround(length_min / l0) < 3 || std::lround(thickness_min / l0) < 3)
      t.fail(std::lround(length_min / l0) < 3 ? "length_min" : "thickness_min",
             fmt::format("a floe needs at least 3 particles across at l0 = {} m", l0));
    const double min_gap = t.get_real("min_gap", 0.5 * l0, Bounds::positive(), "clear gap between floes' circumscribed circles [m]");
    const bool turn = t.get_bool("random_rotation", dim == 3, "turn each floe about z by a uniform angle (3D)");
    if (turn && dim == 2) t.fail("random_rotation", "a 2D floe cannot turn about z");
    const auto seed = static_cast<std::uint64_t>(t.get_int("seed", 1, Bounds::closed(0, 1L << 53), "seed of the placement"));
    const std::string prefix = t.get_string("label_prefix", fmt::format("field{}_", field_index), "text before each floe's number");
    engine::checked_name(t, "label_prefix", prefix);
    const auto waterline = t.optional_real("waterline", {}, "z of the still-water surface the floes float in at t = 0 [m]");
    const auto bottom = t.optional_real("bottom_z", {}, "z the floes' bottoms rest on at t = 0 (a dry bed) [m]");
    if (waterline.has_value() == bottom.has_value()) t.fail("waterline", "give one of waterline (floating) and bottom_z (resting)");
    engine::SplitMix64 rng(seed);
    const long attempts_per_floe = 2000;
    struct Placed {
      double x, y, r;
    };
    std::vector<Placed> placed;
    const double water = waterline ? common::read_fluid_density(root) : 0.0;
    double z0 = 0.0;
    if (!blocks.empty()) {
      z0 = blocks.front().min.z();
      for (const auto& b : blocks) z0 = std::min(z0, b.min.z());
    }
    // The sizes first, placed largest first (random sequential placement packs denser that way).
    const long nl_lo = std::lround(length_min / l0), nl_hi = std::lround(largest.x() / l0);
    const long nt_lo = std::lround(thickness_min / l0), nt_hi = std::lround(largest.z() / l0);
    std::vector<std::pair<long, long>> sizes;  // (plan particles, thickness particles)
    for (long n = 0; n < count; ++n) {
      const long nl = std::min(nl_hi, nl_lo + static_cast<long>(rng.uniform() * static_cast<double>(nl_hi - nl_lo + 1)));
      const long nt = std::min(nt_hi, nt_lo + static_cast<long>(rng.uniform() * static_cast<double>(nt_hi - nt_lo + 1)));
      sizes.emplace_back(nl, nt);
    }
    std::stable_sort(sizes.begin(), sizes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (long n = 0; n < count; ++n) {
      const auto [nl, nt] = sizes[engine::as_size(n)];
      Floe g = f;
      std::shared_ptr<const FloeShape> shape = f.shape->with_particles_along(0, nl, l0);
      if (dim == 3) shape = shape->with_particles_along(1, nl, l0);
      shape = shape->with_particles_along(2, nt, l0);
      g.shape = shape;
      const Vec3 e = shape->extent(l0, dim);
      const double r = 0.5 * (dim == 3 ? std::hypot(e.x(), e.y()) : e.x());
      bool ok = false;
      for (long a = 0; a < attempts_per_floe && !ok; ++a) {
        const double x = lo[0] + r + rng.uniform() * (hi[0] - lo[0] - 2 * r);
        const double y = dim == 3 ? lo[1] + r + rng.uniform() * (hi[1] - lo[1] - 2 * r) : 0.0;
        if (hi[0] - lo[0] < 2 * r || (dim == 3 && hi[1] - lo[1] < 2 * r)) break;
        ok = true;
        for (const auto& q : placed)
          if (std::hypot(x - q.x, y - q.y) < r + q.r + min_gap) {
            ok = false;
            break;
          }
        if (ok) placed.push_back({x, y, r});
      }
      if (!ok)
        t.fail("count", fmt::format("only {} of the {} floes fit in the region (each tried {} places; a floe's circumscribed "
                                    "circle is {:.3g} m across, min_gap {} m): a larger region, fewer or smaller floes",
                                    n, count, attempts_per_floe, 2 * r, min_gap));
      const double angle = turn ? 360.0 * rng.uniform() : 0.0;
      double z;
      if (waterline) {
        const double ratio = g.density_at(l0, dim) / water;
        if (!(ratio < 1.0))
          t.fail(f.mass > 0.0 ? "mass" : "density", "a floe field placed by `waterline` floats: its floes must be lighter than the water");
        double b = *waterline - ratio * e.z();
        if (!blocks.empty()) b = z0 + std::round((b - z0) / l0) * l0;
        z = b + 0.5 * e.z();
      } else {
        z = *bottom + 0.5 * e.z();
      }
      g.centre = Vec3(placed.back().x, placed.back().y, z);
      g.rotation_deg = Vec3(0.0, 0.0, angle);
      g.floating = waterline.has_value();
      g.label = prefix + std::to_string(n + 1);
      if (f.mass > 0.0) g.mass = f.mass * shape->particle_count(l0, dim) / f.shape->particle_count(l0, dim);  // same density
      for (const auto& o : floes)
        if (o.label == g.label) t.fail("label_prefix", fmt::format("floe label '{}' is used twice; give another label_prefix", g.label));
      g.from_field = true, g.table_index = field_index;
      floes.push_back(std::move(g));
    }
    d.notes.push_back(fmt::format("{}: {} floes placed at random (seed {}), plan edge {:.3g}-{:.3g} m, thickness {:.3g}-{:.3g} m",
                                  t.path(), count, seed, std::lround(length_min / l0) * l0, largest.x(),
                                  std::lround(thickness_min / l0) * l0, largest.z()));
    ++field_index;
  }
  // Without floes no contact system runs to read the [material] tables the tanks and solid
  // boxes name; they are checked here instead of being refused as unknown keys.
  if (floes.empty()) {
    std::vector<std::string> named;
    for (const auto& k : tanks(d)) named.push_back(k.material);
    for (const auto& s : solid_boxes(d)) named.push_back(s.material);
    for (const auto& s : structures(d)) named.push_back(s.material);
    common::Materials::check_named(root, named);
  }
}

double Floes::particle_count(const engine::SceneInfo& scene) const {
  double count = 0.0;
  for (const auto& f : floes) count += f.shape->particle_count(scene.spacing, scene.dimension);
  return count;
}

void Floes::build(engine::SceneLayout& layout) {
  auto& d = layout.description;
  auto& bodies = layout.bodies;
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  // Free rigid bodies: their shape's lattice in the body frame, shell = floe wall, inside = floe inner.
  struct FloeFrame {
    Vec3 centre;
    Mat3 rotation;
    const scene::FloeShape* shape;
    std::string label;
  };
  std::vector<FloeFrame> frames;
  auto single_floe_tables = layout.root.tables("floe", "");
  auto floe_array_tables = layout.root.tables("floe_array", "");
  auto floe_field_tables = layout.root.tables("floe_field", "");
  auto floe_table = [&](const Floe& f) -> ConfigTable& {
    if (f.from_field) return floe_field_tables[f.table_index];
    return f.from_array ? floe_array_tables[f.table_index] : single_floe_tables[f.table_index];
  };
  const std::size_t first_point = layout.solid.size();
  const std::size_t solids_before = layout.obstacles.size();  // what the floes must clear
  const engine::Index first_floe_body = static_cast<engine::Index>(bodies.bodies.size());
  double field_mass = 0.0;
  std::size_t field_particles = 0;
  for (auto& f : floes) {
    f.body = static_cast<engine::Index>(bodies.bodies.size());  // added below, once its particles are known
    engine::Body b;
    b.label = f.label;
    b.motion = f.fixed ? engine::BodyMotion::Fixed : engine::BodyMotion::Free;
    if (f.towed) {  // motion/prescribed moves it, as it does a gate
      b.motion = engine::BodyMotion::Prescribed;
      b.prescribed.push_back({0.0, std::numeric_limits<double>::infinity(), f.velocity});
    }
    b.material = f.material;
    b.orientation = rotation_from_degrees(f.rotation_deg);
    const Mat3 rot = b.orientation.toRotationMatrix();
    const Vec3 extent = f.shape->extent(l0, dim);
    // Each shape refuses its own keys when they make a floe too thin for a shell (at the key
    // that sets the size); this is the net for a shape that does not.
    for (int a = 0; a < 3; ++a) {
      const long across = std::lround(extent[a] / l0);
      if (!(dim == 2 && a == 1) && across < 3)
        floe_table(f).fail("shape", fmt::format("floe '{}' (shape \"{}\") is only {} particle(s) across along {} at l0 = {} m; "
                                                "a floe needs at least 3 (a wall shell around inner particles)",
                                                f.label, f.shape_name, across, "xyz"[a], l0));
    }
    const scene::ShapeLattice lattice = f.shape->lattice(l0, dim);
    const double cells = static_cast<double>(lattice.offset.size());
    // The mass, the draft and Eq. 33's check count the particles without building them.
    if (cells != f.shape->particle_count(l0, dim))
      throw std::logic_error(fmt::format("floe shape \"{}\": particle_count() gives {} particles, lattice() builds {}",
                                         f.shape_name, f.shape->particle_count(l0, dim), cells));
    b.mass = f.mass_at(l0, dim);
    const double mp = b.mass / cells;
    for (std::size_t k = 0; k < lattice.offset.size(); ++k) {
      const Vec3& o = lattice.offset[k];  // centred on the CM
      // Each particle stands for its cubic cell: point inertia + the cell's own (l0^2 / 6),
      // which makes the sum the exact inertia of the union of the cells.
      b.inertia_body += mp * ((o.squaredNorm() + l0 * l0 / 6.0) * Mat3::Identity() - o * o.transpose());
      layout.solid.push_back({f.centre + rot * o, f.velocity + f.angular_velocity.cross(rot * o),
                              lattice.shell[k] ? ParticleKind::FloeWall : ParticleKind::FloeInner, f.body});
      layout.solid.back().offset = o;
    }
    b.com = f.centre;
    b.velocity = f.velocity;
    b.angular_velocity = f.angular_velocity;
    b.angular_momentum = b.inertia_world() * f.angular_velocity;
    if (!f.from_field)  // a field's floes are summed up below, not listed one by one
      d.notes.push_back(fmt::format("floe '{}': {} on the lattice, {} particles, mass {:.4g} kg{}", f.label,
                                    f.shape->describe(l0, dim), lattice.offset.size(), b.mass, dim == 2 ? " per m" : ""));
    field_mass += f.from_field ? b.mass : 0.0;
    field_particles += f.from_field ? lattice.offset.size() : 0;
    frames.push_back({f.centre, rot, f.shape.get(), f.label});
    layout.add_body(std::move(b), fmt::format("floe '{}'", f.label));
  }
  if (field_particles > 0)
    d.notes.push_back(fmt::format("floe fields: {} particles, mass {:.4g} kg{} in all", field_particles, field_mass, dim == 2 ? " per m" : ""));
  if (!floes.empty()) d.notes.push_back(fmt::format("{} floe{}", floes.size(), floes.size() == 1 ? "" : "s"));
  auto inside_floe = [l0, dim](const Vec3& r, const FloeFrame& fr) {
    return fr.shape->near(fr.rotation.transpose() * (r - fr.centre), kOverlapFraction * l0, l0, dim);
  };
  // Floes must not overlap each other or leave a tank's interior at the start.
  for (std::size_t pi = first_point; pi < layout.solid.size(); ++pi) {
    const auto& p = layout.solid[pi];
    if (p.kind != engine::kind_number(ParticleKind::FloeWall)) continue;
    const engine::Body& b = bodies.bodies[engine::as_size(p.body)];
    auto& table = floe_table(floes[engine::as_size(p.body - first_floe_body)]);
    for (std::size_t k = 0; k < frames.size(); ++k)
      if (frames[k].label != b.label && inside_floe(p.r, frames[k]))
        table.fail("centre", fmt::format("floes '{}' and '{}' overlap at the start (particles closer than {:.2g} l0); "
                                         "move them apart",
                                         b.label, frames[k].label, kOverlapFraction));
    for (const auto& k : layout.interiors) {
      if (!in_interior(k, p.r, l0, dim))
        table.fail("centre", fmt::format("floe '{}' reaches outside the interior of tank '{}' at ({:.4g}, {:.4g}, {:.4g}) m",
                                         b.label, k.label, p.r.x(), p.r.y(), p.r.z()));
    }
    // Nor start inside a solid box (a gate): its particles and the floe's would overlap.
    for (std::size_t si = 0; si < solids_before; ++si)
      if (layout.obstacles[si].covers(p.r))
        table.fail("centre", fmt::format("floe '{}' overlaps {} at the start (particles closer than {:.2g} l0) "
                                         "at ({:.4g}, {:.4g}, {:.4g}) m; move it clear",
                                         b.label, layout.obstacles[si].what, kOverlapFraction, p.r.x(), p.r.y(), p.r.z()));
  }
  // The fluid lattice leaves a hole for every floe.
  for (const auto& fr : frames)
    layout.obstacles.push_back({fmt::format("floe '{}'", fr.label), [fr, inside_floe](const Vec3& r) { return inside_floe(r, fr); }});
}

const std::vector<Floe>& floes(const engine::SceneDescription& d) {
  static const std::vector<Floe> none;
  const auto* p = d.find<Floes>();
  return p ? p->floes : none;
}

const Floe* floe_of_body(const engine::SceneDescription& d, engine::Index body) {
  for (const auto& f : floes(d))
    if (f.body == body) return &f;
  return nullptr;
}

}  // namespace systems::scene
