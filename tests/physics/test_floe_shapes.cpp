// SPDX-License-Identifier: MIT
// The cylinder floe shape (systems/shapes/cylinder.hpp) through the engine's floe interface,
// against closed forms: its mass and inertia (a solid cylinder), its faces and normals (the caps
// flat, the rim outward, the surface closed), a flat drop onto the floor (damped-Hertz contact
// time of the whole cap, as the cuboid of test_dem_scenes.cpp) and its floating draft
// (Archimedes, as the cuboid of test_float.cpp). Bad cylinder keys are refused (exit 2).
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/wall_normals.hpp"
#include "tests/support/damped_hertz.hpp"
#include "tests/support/scene_runner.hpp"
#include "systems/components/particle_kind.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace {
constexpr double kRadius = 0.0375, kDensity = 868.0;

struct Built {
  double mass, cells, layers;
  engine::Mat3 inertia;
  engine::Vec3 centroid;
};
Built built_cylinder(double l0) {
  auto sim = floe_test::load_scene("dem_drop_cylinder_3d.toml", {fmt::format("spacing={}", l0)});
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  const auto off = sim->store().column<engine::BodyOffset>();
  engine::Vec3 sum = engine::Vec3::Zero();
  double zmin = 1e300, zmax = -1e300;
  for (auto i : body.particles) {
    sum += off[static_cast<std::size_t>(i)];
    zmin = std::min(zmin, off[static_cast<std::size_t>(i)].z()), zmax = std::max(zmax, off[static_cast<std::size_t>(i)].z());
  }
  const double n = static_cast<double>(body.particles.size());
  return {body.mass, n, std::round((zmax - zmin) / l0) + 1, body.inertia_body, sum / n};
}
}  // namespace

// On the lattice the disc is a set of l0 x l0 columns, so its area is N_col l0^2, not pi r^2:
// the closed forms hold with R the radius of equal area. What is left is the discretisation
// of the rim (cells half in, half out), whose effect on the second moment falls as the
// lattice refines, about as (l0 / r)^2: 0.64 % at r = 7.5 l0 and 0.12 % at 15 l0, held to 1 %
// and 0.3 %. A wrong formula is off by far more: the I_zz of the square of equal area is 4.7 %
// higher, the axes swapped 80 %.
TEST_CASE("FloeShapes.cylinder_mass_and_inertia_match_the_closed_forms_of_a_solid_cylinder") {
  for (double l0 : {0.005, 0.0025}) {
    const auto b = built_cylinder(l0);
    const double h = b.layers * l0, columns = b.cells / b.layers;
    const double r_equal = std::sqrt(columns * l0 * l0 / std::numbers::pi);
    const double izz = b.mass * r_equal * r_equal / 2, ixx = b.mass * (3 * r_equal * r_equal + h * h) / 12;
    MESSAGE(fmt::format("l0 = {} m: {} columns (pi r^2 / l0^2 = {:.1f}), R = {:.5f} m; I_zz {:.4e} vs {:.4e} ({:+.3f} %), I_xx "
                        "{:.4e} vs {:.4e} ({:+.3f} %), I_yy {:+.3f} %",
                        l0, columns, std::numbers::pi * kRadius * kRadius / (l0 * l0), r_equal, b.inertia(2, 2), izz,
                        100 * (b.inertia(2, 2) / izz - 1), b.inertia(0, 0), ixx, 100 * (b.inertia(0, 0) / ixx - 1),
                        100 * (b.inertia(1, 1) / ixx - 1)));
    // Mass: density x the cells' volume, and the equal-area disc is the circle to within the rim.
    CHECK(b.mass == doctest::Approx(kDensity * b.cells * l0 * l0 * l0).epsilon(1e-12));
    CHECK(std::abs(r_equal / kRadius - 1) < l0 / kRadius);
    // Centred on the axis, principal axes along the body frame.
    CHECK(b.centroid.norm() < 1e-12);
    const double tol = l0 == 0.005 ? 0.01 : 0.003;
    CHECK(std::abs(b.inertia(2, 2) / izz - 1) < tol);
    CHECK(std::abs(b.inertia(0, 0) / ixx - 1) < tol);
    CHECK(std::abs(b.inertia(1, 1) / ixx - 1) < tol);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) CHECK(std::abs(b.inertia(i, j)) < 1e-12 * izz);
  }
}

// The lattice rules of common/wall_normals.hpp on the disc: the caps are faces with normals
// +-z exactly; every rim particle's normal points away from the axis (within the 45 deg of a
// staircase step); the exposed cell faces close the surface (their sum is zero), and their
// horizontal part over the rim is the lattice's projected outline: sum of |A_x| = 2 x (the
// disc's extent along y, in cells) per layer, as for any lattice body.
TEST_CASE("FloeShapes.cylinder_caps_are_flat_faces_and_the_rim_normals_point_outward") {
  auto sim = floe_test::load_scene("dem_drop_cylinder_3d.toml");
  auto& store = sim->store();
  const auto& bodies = sim->resources().get<engine::BodyStore>();
  const auto pos = store.column<engine::Position>();
  const auto off = store.column<engine::BodyOffset>();
  const auto kind = store.column<engine::Kind>();
  const double l0 = sim->scene().info.spacing;
  std::vector<engine::Vec3> normal(pos.size()), area(pos.size());
  std::vector<std::uint8_t> face(pos.size());
  systems::common::compute_wall_normals(bodies, pos, off, kind, l0, 3, normal, face, area);
  const auto& disc = bodies.bodies.back();
  double zmax = -1e300;
  for (auto i : disc.particles) zmax = std::max(zmax, off[static_cast<std::size_t>(i)].z());
  engine::Vec3 closed = engine::Vec3::Zero();
  int cap_faces = 0, rim = 0, rim_outward = 0, walls = 0;
  double abs_ax = 0, ymin = 1e300, ymax = -1e300;
  for (auto i : disc.particles) {
    const auto k = static_cast<std::size_t>(i);
    if (static_cast<systems::ParticleKind>(kind[k]) != systems::ParticleKind::FloeWall) continue;
    ++walls;
    closed += area[k];
    abs_ax += std::abs(area[k].x());
    ymin = std::min(ymin, off[k].y()), ymax = std::max(ymax, off[k].y());
    const bool cap = std::abs(std::abs(off[k].z()) - zmax) < 1e-12;
    const engine::Vec3 radial(off[k].x(), off[k].y(), 0.0);
    if (cap && face[k]) {
      ++cap_faces;
      CHECK(normal[k].isApprox(engine::Vec3(0, 0, off[k].z() > 0 ? 1 : -1), 1e-12));
    } else if (!cap) {
      ++rim;
      rim_outward += normal[k].dot(radial.normalized()) > std::cos(std::numbers::pi / 4) - 1e-9 &&
                             std::abs(normal[k].z()) < 1e-12
                         ? 1
                         : 0;
    }
  }
  const double layers = std::round(2 * zmax / l0) + 1;
  MESSAGE(fmt::format("{} wall particles: {} cap faces, {} rim ({} outward within 45 deg); sum A = ({:.2g}, {:.2g}, {:.2g}); sum "
                      "|A_x| = {} (2 x {} cells x {} layers)",
                      walls, cap_faces, rim, rim_outward, closed.x(), closed.y(), closed.z(), abs_ax,
                      std::round((ymax - ymin) / l0) + 1, layers));
  CHECK(cap_faces > 0);
  CHECK(rim > 0);
  CHECK(rim_outward == rim);
  CHECK(closed.norm() < 1e-12);
  CHECK(abs_ax == doctest::Approx(2 * (std::round((ymax - ymin) / l0) + 1) * layers));
}

// Dropped flat from 2 cm, the disc lands on its whole cap at once: t_c of one pair carrying
// m / N_cap, within 5 %, and the damped rebound within 0.02 (the cuboid's tolerances; the
// references in tests/support/damped_hertz.hpp).
TEST_CASE("FloeShapes.cylinder_dropped_flat_has_the_hertz_contact_time_of_its_cap") {
  auto sim = floe_test::load_scene("dem_drop_cylinder_3d.toml");
  const auto& disc = sim->resources().get<engine::BodyStore>().bodies.back();
  const auto off = sim->store().column<engine::BodyOffset>();
  double zmin = 1e300, cap = 0;
  for (auto i : disc.particles) zmin = std::min(zmin, off[static_cast<std::size_t>(i)].z());
  for (auto i : disc.particles) cap += off[static_cast<std::size_t>(i)].z() < zmin + 1e-9 ? 1 : 0;
  const double mass = disc.mass, l0 = sim->scene().info.spacing;
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < clock.end_time - 1e-12) sim->step();
  sim->observe();
  std::map<std::string, double> o;
  for (const auto& [n, v] : sim->resources().get<engine::Observables>().values) o[n] = v;
  const double v = std::sqrt(2 * 9.81 * 0.02), m_kl = mass / cap;
  const double t_c = floe_test::hertz::contact_time(m_kl, floe_test::hertz::kPpOnPlexiglass, v, l0);
  const double kE = floe_test::hertz::kE;
  MESSAGE(fmt::format("disc drop ({} cap particles): e = {:.4f} (damped Hertz {:.4f}), t_c = {:.4e} s (Hertz {:.4e} s, {:+.2f} %)",
                      cap, o.at("rebound_ratio"), kE, o.at("contact_time_s"), t_c, 100 * (o.at("contact_time_s") / t_c - 1)));
  CHECK(std::abs(o.at("rebound_ratio") - kE) < 0.02);
  CHECK(std::abs(o.at("contact_time_s") / t_c - 1) < 0.05);
}

// Released 0.14 mm from its equilibrium in still water (scenes/float_cylinder_3d.toml), the
// disc settles at the Archimedes draft of its height within 0.75 spacing, averaged over
// [0.3, 0.6] s, after the tank's start-up ringing.
TEST_CASE("FloeShapes.cylinder_floats_at_its_archimedes_draft") {
  auto sim = floe_test::load_scene("float_cylinder_3d.toml");
  const auto& disc = sim->resources().get<engine::BodyStore>().bodies.back();
  const double l0 = sim->scene().info.spacing, height = 8 * l0, weight = disc.mass * 9.81;
  auto& clock = sim->resources().get<engine::Clock>();
  double next = 0.01, draft = 0, force = 0;
  int samples = 0;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    if (clock.time < next - 1e-12) continue;
    next += 0.01;
    sim->observe();
    if (clock.time < 0.3) continue;
    draft += sim->resources().get<engine::Observables>().values.at(0).second;
    force += floe_test::hydro(disc).force.z();
    ++samples;
  }
  REQUIRE(samples > 25);
  draft /= samples, force /= samples;
  const double archimedes = kDensity / 1000.0 * height;
  MESSAGE(fmt::format("disc: mean draft {:.3f} mm (Archimedes {:.3f} mm, {:+.2f} l0); mean F_h {:.5f} N vs weight {:.5f} N ({:+.2f} %)",
                      1e3 * draft, 1e3 * archimedes, (draft - archimedes) / l0, force, weight, 100 * (force / weight - 1)));
  // The gauge knows the surface to about l0/2 (tests/physics/test_float.cpp, kDraftBound); the
  // staircased rim gets a quarter spacing more. Measured +0.58 l0. The mean F_h of a freely
  // floating body is its weight by Newton's law, whatever the coupling: printed, not checked.
  CHECK(std::abs(draft - archimedes) < 0.75 * l0);
}

TEST_CASE("FloeShapes.bad_cylinder_keys_are_refused_with_the_key_and_what_is_accepted") {
  const std::string scene = floe_test::read_file(std::string(FLOE_SOURCE_DIR) + "/scenes/dem_drop_cylinder_3d.toml");
  auto refused = [&](const std::string& from, const std::string& to, const std::string& expected) {
    std::string text = scene;
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    const auto r = floe_test::run_floe("check " + floe_test::write_temp("bad_cylinder.toml", text));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(expected) != std::string::npos);
  };
  refused("shape = \"cylinder\"", "shape = \"cylinda\"",
          "shape: unknown shape \"cylinda\"; accepted: \"cuboid\" (a box: size = [x, y, z]), \"cylinder\"");
  refused("radius = 0.0375", "radius = 0.006", "radius: 0.006 m gives 2 particle(s) across at l0 = 0.005 m; a floe needs at least 3");
  refused("radius = 0.0375", "radius = -0.01", "radius");
  refused("height = 0.0195", "height = 0.01", "height: 0.01 m is 2 particle layer(s) at l0 = 0.005 m; a floe needs at least 3");
  refused("radius = 0.0375", "size = [0.02, 0.02, 0.02]", "radius");  // a cylinder has no size: radius is missing
  // An array told to fit a reservoir shortens its floes by whole particles: a disc cannot be.
  refused("[[floe]]\nlabel = \"disc\"", "[[floe_array]]\nrows = 1\ncolumns = 2\ngap = 0.005\nfit_x = [0.0, 0.1]",
          "fit_x: shape \"cylinder\" cannot be shortened along x to fit");
  // In 2D (a section of the tank) a vertical cylinder's section is a rectangle.
  const auto r = floe_test::run_floe("check " + floe_test::write_temp("cylinder_2d.toml", R"(dimension = 2
spacing = 0.005
end_time = 0.05
solver = "dem"
[domain]
min = [-0.05, -0.05]
max = [0.25, 0.25]
[[tank]]
min = [0.0, 0.0]
max = [0.2, 0.2]
[[floe]]
shape = "cylinder"
radius = 0.02
height = 0.02
centre = [0.1, 0.1]
density = 868.0
material = "pp"
[material.pp]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
)"));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("[floe[0]] shape: \"cylinder\" needs dimension = 3") != std::string::npos);
}
