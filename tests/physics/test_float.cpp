// SPDX-License-Identifier: MIT
// A block released in still water (scenes/float_rest_2d.toml, l0 = 2.5 mm): it settles at
// its Archimedes draft d = (rho_s / rho_f) h (../shared/validation/analytic_floating_block_
// draft.csv) within 0.6 particle spacing (kDraftBound). Averages over [0.5, 1.5] s: the 2D tank barely damps the heave (about
// +-1.5 mm, period ~0.27 s), so one sample is not the equilibrium; several periods are.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

namespace {
/// The draft's bound, in l0: the gauge reads the water surface as the top fluid particle plus
/// l0/2, and the first layer of fluid sits on the lattice, so the surface is known to about half a
/// spacing; 0.6 l0 is that and a tenth more. Measured: +0.45 l0 (2D), -0.27 l0 (2D, pair form).
/// The mean pressure force of a freely floating body equals its weight by Newton's law whatever
/// the coupling does (it is printed, not checked); a coupling that carries the wrong force shows
/// in the draft. Checked: with the face pressure force scaled by 0.97 the 2D block floats
/// +0.68 l0 off its draft (its mean F_h still -0.02 % of the weight): outside this bound, inside
/// the one spacing (and the 2 % on F_h) used before.
constexpr double kDraftBound = 0.6;
/// Steps a floating-block scene to its end, sampling every 0.01 s from t_from on: the mean,
/// lowest and highest draft (observable draft_m) and the mean vertical pressure force.
struct FloatStats {
  double draft = 0, lo = 1e300, hi = -1e300, force = 0;
  int samples = 0;
};
FloatStats float_stats(engine::Simulation& sim, double t_from) {
  const auto& body = sim.resources().get<engine::BodyStore>().bodies.back();
  auto& clock = sim.resources().get<engine::Clock>();
  FloatStats s;
  double next = 0.01;
  while (clock.time < clock.end_time - 1e-12) {
    sim.step();
    if (clock.time < next - 1e-12) continue;
    next += 0.01;
    sim.observe();
    if (clock.time < t_from) continue;
    for (const auto& [name, v] : sim.resources().get<engine::Observables>().values)
      if (name == "draft_m") s.draft += v, s.lo = std::min(s.lo, v), s.hi = std::max(s.hi, v);
    s.force += floe_test::hydro(body).force.z();
    ++s.samples;
  }
  if (s.samples > 0) s.draft /= s.samples, s.force /= s.samples;
  return s;
}

void check_block_floats(const std::vector<std::string>& overrides, const char* what) {
  auto sim = floe_test::load_scene("float_rest_2d.toml", overrides);
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  const double l0 = sim->scene().info.spacing;
  // The block's height and mass on the lattice (8 particles of 2.5 mm, 868 kg/m^3).
  const double height = 8 * l0, weight = body.mass * 9.81;
  const auto st = float_stats(*sim, 0.5);
  REQUIRE(st.samples > 90);
  const double draft = st.draft, force = st.force;
  const double archimedes = 868.0 / 1000.0 * height;
  MESSAGE(fmt::format("{}: mean draft {:.3f} mm (Archimedes {:.3f} mm, {:+.2f} l0); mean F_h {:.4f} N/m vs weight {:.4f} N/m ({:+.2f} %)",
                      what, 1e3 * draft, 1e3 * archimedes, (draft - archimedes) / l0, force, weight, 100 * (force / weight - 1)));
  CHECK(std::abs(draft - archimedes) < kDraftBound * l0);
}
}  // namespace

TEST_CASE("Float.block_in_still_water_settles_at_its_draft") {
  check_block_floats({}, "Eq. 18 + faces (floe)");
}

// Eq. 30 as written (the paper scenes' `pressure_at = "particles"`) takes P at the particle
// centres, half a spacing above the bottom face, and one area along the bisector at the bottom
// corners (short of the two faces' vertical area): the block floats deeper than with the face
// pressure, by l0/2 for the first and about a tenth of l0 for the corners of this block.
TEST_CASE("Float.eq30_at_the_particles_floats_the_block_deeper_by_about_half_a_spacing") {
  auto faces = floe_test::load_scene("float_rest_2d.toml");
  auto particles = floe_test::load_scene("float_rest_2d.toml", {R"(system.couple/pressure_force.pressure_at="particles")"});
  const double l0 = faces->scene().info.spacing;
  const auto a = float_stats(*faces, 0.5), b = float_stats(*particles, 0.5);
  MESSAGE(fmt::format("draft with the face pressure {:.3f} mm, with Eq. 30 at the particles {:.3f} mm ({:+.2f} l0)", 1e3 * a.draft,
                      1e3 * b.draft, (b.draft - a.draft) / l0));
  CHECK(b.draft - a.draft > 0.4 * l0);
  CHECK(b.draft - a.draft < 1.0 * l0);
}

// `surface_head` adds the head of the half spacing between the surface particles' centres,
// where the PPE puts P = 0, and the water's top, rho |g| l0/2, to every wet face. Newton's law
// fixes a floating block's mean force at its weight, so the extra head on its bottom replaces
// l0/2 of draft: the block rises by l0/2 and floats at Archimedes' draft. Bound: each run's mean
// draft carries the averaging error of the tank's heave ringing (+-1.5 mm at a period of ~0.27 s
// over 1 s, under A/(pi N) = 0.05 l0), and the draft gauge its l0/2 staircase in the
// difference's common part; 0.2 l0 is twice the first for both runs with room for the gauge's
// mean. A head of l0 or of none would fail both checks. Measured: +0.49 l0 lift, -0.06 l0 off
// Archimedes (the block without the head: +0.43 l0).
TEST_CASE("Float.the_surface_head_lifts_the_block_by_half_a_spacing_to_its_draft") {
  auto without = floe_test::load_scene("float_rest_2d.toml");
  auto with = floe_test::load_scene("float_rest_2d.toml", {"system.couple/pressure_force.surface_head=true"});
  const double l0 = without->scene().info.spacing, archimedes = 868.0 / 1000.0 * 8 * l0;
  const auto a = float_stats(*without, 0.5), b = float_stats(*with, 0.5);
  MESSAGE(fmt::format("draft without the surface head {:.3f} mm, with it {:.3f} mm (lift {:+.2f} l0; Archimedes {:.3f} mm, {:+.2f} l0)",
                      1e3 * a.draft, 1e3 * b.draft, (a.draft - b.draft) / l0, 1e3 * archimedes, (b.draft - archimedes) / l0));
  CHECK(std::abs((a.draft - b.draft) / l0 - 0.5) < 0.2);
  CHECK(std::abs(b.draft - archimedes) < 0.2 * l0);
}

// The momentum-conserving form (test_action_reaction.cpp) changes the fluid's momentum equation
// near every wall and floe and the floe's force; it has to float the block as well.
TEST_CASE("Float.block_floats_at_its_draft_with_the_conservative_pair_coupling") {
  check_block_floats({"system.mps/pressure_gradient.form=\"conservative\""}, "conservative pair form");
}

namespace {
struct HeldForce {
  double mean, standard_error, archimedes;
};
// Mean F_h,z on the held block of scenes/float_held_2d.toml over [t0, t1] (10 sub-windows
// give the standard error), and rho g A_sub from the block's particles; `overrides` tow it.
HeldForce held_block_force(double l0, double t0, double t1, std::vector<std::string> overrides = {}) {
  const bool towed = !overrides.empty();
  overrides.push_back(fmt::format("spacing={}", l0)), overrides.push_back(fmt::format("end_time={}", t1));
  auto sim = floe_test::load_scene("float_held_2d.toml", overrides);
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  REQUIRE(body.motion == (towed ? engine::BodyMotion::Prescribed : engine::BodyMotion::Fixed));
  const auto& pos = sim->store().column<engine::Position>();
  double bottom = 1e300, left = 1e300, right = -1e300;
  for (engine::Index i : body.particles) {
    bottom = std::min(bottom, pos[static_cast<std::size_t>(i)].z() - 0.5 * l0);
    left = std::min(left, pos[static_cast<std::size_t>(i)].x() - 0.5 * l0);
    right = std::max(right, pos[static_cast<std::size_t>(i)].x() + 0.5 * l0);
  }
  auto& clock = sim->resources().get<engine::Clock>();
  const double window = (t1 - t0) / 10;
  std::vector<double> sum(10, 0.0), count(10, 0.0);
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    if (clock.time <= t0) continue;
    const auto k = std::min<std::size_t>(9, static_cast<std::size_t>((clock.time - t0) / window));
    sum[k] += floe_test::hydro(body).force.z(), count[k] += 1;
  }
  double mean = 0, var = 0;
  for (std::size_t k = 0; k < 10; ++k) mean += sum[k] / count[k] / 10;
  for (std::size_t k = 0; k < 10; ++k) var += std::pow(sum[k] / count[k] - mean, 2) / 9;
  return {mean, std::sqrt(var / 10), 1000.0 * 9.81 * (right - left) * (0.10 - bottom)};
}
// The 1.25 mm tolerance of the held block (below): 2 % of rho g A_sub, the mean's standard error
// under 1 % of it.
void check_archimedes(const HeldForce& h, const char* what) {
  MESSAGE(fmt::format("{} block, l0 = 1.25 mm: F_h,z {:.4f} +- {:.4f} N/m vs rho g A_sub {:.4f} N/m ({:+.2f} % +- {:.2f} %)",
                      what, h.mean, h.standard_error, h.archimedes, 100 * (h.mean / h.archimedes - 1),
                      100 * h.standard_error / h.archimedes));
  CHECK(h.standard_error / h.archimedes < 0.01);
  CHECK(std::abs(h.mean / h.archimedes - 1) < 0.02);
}
}  // namespace

// A block held fixed in still water (scenes/float_held_2d.toml, 7.25 x 1.95 cm, bottom 17.5 mm
// below the surface) feels the weight of the water it displaces, rho g A_sub, within 2 %. The
// fluid puts P = 0 at its surface particles' centres, half a spacing below the water line, so
// the force falls short at about first order in l0: over [0.3, 0.6] s (after the tank's
// start-up ringing), -8.6 % at 5 mm, -3.4 % at 2.5 mm, -1.2 % at 1.25 mm (docs/validation.md).
// The test runs 1.25 mm (80 particles over the depth). The instantaneous force is noisy (MPS
// pressure noise), so the mean's standard error, from ten sub-windows, must be below 1 % for
// the 2 % tolerance to test the physics rather than the noise.
TEST_CASE("Float.held_block_feels_the_archimedes_force_of_its_submerged_volume") {
  check_archimedes(held_block_force(0.00125, 0.3, 0.6), "held");
}

// The held block towed instead, along x at 2 cm/s (0.6 s: 1.2 cm, a sixth of its length):
// the water holds it up as it does the held block, the same 2 % from rho g A_sub at 1.25 mm
// with the same standard-error bound. The towing adds a drag of ~rho C_d h U^2 / 2 ~ 0.01 N/m
// along x and nothing along z, a thousandth of the 12 N/m buoyancy, so the held test's
// tolerance holds unchanged; a towed floe the coupling skipped would feel nothing.
TEST_CASE("Float.towed_block_feels_the_archimedes_force_of_its_submerged_volume") {
  check_archimedes(held_block_force(0.00125, 0.3, 0.6, {"floe.0.fixed=false", "floe.0.towed=true", "floe.0.velocity=[0.02, 0.0]"}),
                   "towed");
}

// A towed floe moves exactly at its velocity, whatever the water does: the body and every
// particle of it have moved U t along x and nothing else (motion/prescribed, as a gate).
TEST_CASE("Float.towed_block_moves_at_its_velocity") {
  constexpr double speed = 0.02;
  auto sim = floe_test::load_scene("float_held_2d.toml", {"spacing=0.005", "end_time=0.2", "floe.0.fixed=false", "floe.0.towed=true",
                                                          fmt::format("floe.0.velocity=[{}, 0.0]", speed)});
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  REQUIRE(body.motion == engine::BodyMotion::Prescribed);
  const engine::Vec3 com0 = body.com;
  std::vector<engine::Vec3> start;
  for (engine::Index i : body.particles) start.push_back(sim->store().column<engine::Position>()[static_cast<std::size_t>(i)]);
  auto& clock = sim->resources().get<engine::Clock>();
  double largest_force = 0.0;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    largest_force = std::max(largest_force, floe_test::hydro(body).force.norm());
  }
  CHECK(largest_force > 1.0);  // the water pushes on it (~12 N/m up) ...
  const engine::Vec3 moved(speed * clock.time, 0.0, 0.0);  // ... and it does not give way
  CHECK((body.com - com0 - moved).norm() < 1e-12);
  CHECK((body.velocity - engine::Vec3(speed, 0.0, 0.0)).norm() == 0.0);
  const auto& pos = sim->store().column<engine::Position>();
  double worst = 0.0;
  for (std::size_t k = 0; k < body.particles.size(); ++k)
    worst = std::max(worst, (pos[static_cast<std::size_t>(body.particles[k])] - start[k] - moved).norm());
  CHECK(worst < 1e-12);
}

// The same block height in 3D (8 particles of 2.5 mm, 868 kg/m^3), on a footprint of 10 x 10
// particles in a 6.25 x 6.25 cm tank 5 cm deep so that the test runs in CI; the draft depends on
// the densities and the height only. Released at 17.5 mm (Archimedes: 17.36 mm); averaged
// over [0.3, 0.6] s, after the tank's start-up ringing, about one heave period (~0.27 s).
namespace {
void check_block_floats_3d(const std::vector<std::string>& overrides, const char* what) {
  const std::string scene = R"(
format = 1
dimension = 3
spacing = 0.0025
end_time = 0.6
gravity = [0.0, 0.0, -9.81]
[domain]
min = [-0.02, -0.02, -0.02]
max = [0.085, 0.085, 0.12]
[fluid]
density = 1000.0
viscosity = 1.0e-6
[time]
courant = 0.2
max_velocity = 2.43
[[tank]]
min = [0.0, 0.0, 0.0]
max = [0.0625, 0.0625, 0.10]
material = "plexiglass"
[[fluid_block]]
min = [0.0, 0.0, 0.0]
max = [0.0625, 0.0625, 0.05]
[[floe]]
label = "B1"
size = [0.025, 0.025, 0.0195]
waterline = 0.05
centre = [0.03125, 0.03125]
density = 868.0
material = "polypropylene"
[material.plexiglass]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.412
[material.polypropylene]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
[output]
every = 0.01
snapshots = false
[[observable]]
type = "draft"
name = "draft_m"
gauge_x = 0.00625
gauge_y = 0.03125
)";
  auto sim = floe_test::load_text(scene, overrides);
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  const double l0 = sim->scene().info.spacing, height = 8 * l0, weight = body.mass * 9.81;
  const auto st = float_stats(*sim, 0.3);
  REQUIRE(st.samples > 25);
  const double draft = st.draft, force = st.force, lo = st.lo, hi = st.hi;
  const double archimedes = 868.0 / 1000.0 * height;
  MESSAGE(fmt::format("3D, {}: mean draft {:.3f} mm (range {:.2f}-{:.2f}; Archimedes {:.3f} mm, {:+.2f} l0); mean F_h {:.5f} N vs weight "
                      "{:.5f} N ({:+.2f} %)",
                      what, 1e3 * draft, 1e3 * lo, 1e3 * hi, 1e3 * archimedes, (draft - archimedes) / l0, force, weight,
                      100 * (force / weight - 1)));
  CHECK(std::abs(draft - archimedes) < kDraftBound * l0);
}
}  // namespace

TEST_CASE("Float.block_in_still_water_3d_settles_at_its_draft") { check_block_floats_3d({}, "Eq. 18 + faces (floe)"); }

TEST_CASE("Float.block_floats_at_its_draft_in_3d_with_the_conservative_pair_coupling") {
  check_block_floats_3d({"system.mps/pressure_gradient.form=\"conservative\""}, "conservative pair form");
}
