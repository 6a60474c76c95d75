// SPDX-License-Identifier: MIT
// Rigid-body contact (paper §4.2) against closed forms: face detection and normals, the
// duration and restitution of a damped Hertz impact, friction on a slope, momentum in a
// floe-floe collision, and the Eq. 33 sub-cycle.
//
// Reference for the impacts: a floe landing flat on N = 16 pairs at once moves like one Hertz
// contact of mass m_kl = m / N (dem/contact_force.hpp), so
//   t_c = 2.87 (m_kl^2 / (l_kl E_kl^2 v))^(1/5) x tau(alpha) / tau(0),
//   e   = e(alpha), alpha = sqrt(4.5) xi_n,
// with tau and e from ../shared/validation/analytic_damped_hertz_restitution_vs_alpha.csv
// (contact ended at zero overlap, as floe does). Tolerances are the issue's: 5 % on t_c, 0.02
// on e. The sub-step is t_c / 100 (Eq. 33), so t_c is resolved to 1 %.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/dem/contact_force.hpp"
#include "tests/support/scene_runner.hpp"
#include "tests/support/system_fixture.hpp"
#include "systems/components/particle_kind.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <map>

using namespace engine;
using systems::ParticleKind;

namespace {

constexpr double kL0 = 0.005;
const double kPairModulus = 1.0 / ((1 - 0.37 * 0.37) / 1.0e9 + (1 - 0.40 * 0.40) / 3.3e9);  // PP on plexiglass, Eq. 20

std::string materials(double xi, bool tank = true) {
  return fmt::format(R"({1}
[material.pp]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
damping_ratio = {0}
)",
                     xi, tank ? fmt::format("\n[material.plexiglass]\nyoungs_modulus = 1.0e9\npoisson_ratio = 0.37\n"
                                            "friction = 0.412\ndamping_ratio = {}", xi)
                              : "");
}

/// A 2 x 2 x 1.5 cm floe (4 x 4 x 3 particles) in a plexiglass tank; `floe_extra` adds keys to it.
std::string box_scene(double end_time, double dt, const std::string& gravity, const std::string& centre,
                      const std::string& floe_extra, double xi, double tank_length = 0.1) {
  return fmt::format(R"(
dimension = 3
spacing = {}
end_time = {}
solver = "dem"
gravity = {}
[time]
dt = {}
[domain]
min = [-0.05, -0.05, -0.05]
max = [{}, 0.15, 0.15]
[[tank]]
label = "tank"
min = [0.0, 0.0, 0.0]
max = [{}, 0.1, 0.1]
material = "plexiglass"
[[floe]]
label = "F"
size = [0.02, 0.02, 0.015]
centre = {}
density = 868.0
material = "pp"
{}
{}
[[observable]]
type = "rebound_ratio"
name = "e"
[[observable]]
type = "contact_time"
name = "t_c"
)",
                     kL0, end_time, gravity, dt, tank_length + 0.05, tank_length, centre, floe_extra, materials(xi));
}

struct Impact {
  double e, t_c, substep;
  long max_substeps;
};

/// A floe 0.5 mm above the floor moving down at v without gravity.
Impact impact(double xi, double v, double dt) {
  const double gap = 0.0005;
  const double end = gap / v + 4e-4;
  auto sim = floe_test::load_text(box_scene(end, dt, "[0.0, 0.0, 0.0]", fmt::format("[0.05, 0.05, {}]", 0.0075 + gap),
                                            fmt::format("velocity = [0.0, 0.0, {}]", -v), xi));
  auto& clock = sim->resources().get<Clock>();
  Impact r{0, 0, 1e300, 0};
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    const long n = static_cast<long>(sim->diagnostics().get("dem_substeps", 1));
    if (n > 1) r.substep = std::min(r.substep, sim->diagnostics().get("dem_substep_s")), r.max_substeps = std::max(r.max_substeps, n);
  }
  sim->observe();
  const auto& obs = sim->resources().get<Observables>().values;
  for (const auto& [name, value] : obs) (name == "e" ? r.e : r.t_c) = value;
  return r;
}

/// Linear interpolation in the damped-Hertz table: column 1 = e, column 2 = tau.
double hertz_table(double alpha, int column) {
  const auto c = floe_test::read_columns(std::string(FLOE_SOURCE_DIR) + "/tests/data/analytic_damped_hertz_restitution_vs_alpha.csv",
                                         {"alpha", "e_sep_at_zero_overlap", "tau_contact"});
  for (std::size_t i = 0; i + 1 < c[0].size(); ++i)
    if (alpha >= c[0][i] && alpha <= c[0][i + 1]) {
      const double s = (alpha - c[0][i]) / (c[0][i + 1] - c[0][i]);
      return c[static_cast<std::size_t>(column)][i] + s * (c[static_cast<std::size_t>(column)][i + 1] - c[static_cast<std::size_t>(column)][i]);
    }
  FAIL("alpha outside the table");
  return 0;
}

}  // namespace

TEST_CASE("DemContact.faces_and_outward_normals_from_the_neighbour_count") {
  auto sim = floe_test::load_text(box_scene(1e-3, 1e-4, "[0.0, 0.0, 0.0]", "[0.05, 0.05, 0.05]", "", 0.05));
  sim->step();  // setup computes the normals
  auto& store = sim->store();
  const auto normal = store.column<systems::WallNormal>();
  const auto face = store.column<systems::FaceFlag>();
  const auto off = store.column<BodyOffset>();
  const auto wall = store.range(ParticleKind::FloeWall);
  // 4 x 4 x 3 lattice: 48 particles, 2 x 2 x 1 inside, 44 on the shell. Face particles are the
  // interiors of the six faces: 2 (4 - 2)(4 - 2) + 4 (4 - 2)(3 - 2) = 8 + 8 = 16.
  REQUIRE(wall.size() == 44);
  int faces = 0;
  for (Index i = wall.begin; i < wall.end; ++i) {
    const auto si = static_cast<std::size_t>(i);
    CHECK(normal[si].norm() == doctest::Approx(1.0));
    CHECK(normal[si].dot(off[si]) > 0.0);  // outward
    if (!face[si]) continue;
    ++faces;
    // A face normal is an axis: the one along which the particle is outermost.
    int axis = 0;
    const Vec3 rel = off[si].cwiseQuotient(Vec3(0.0075, 0.0075, 0.005));
    rel.cwiseAbs().maxCoeff(&axis);
    CHECK(std::abs(normal[si][axis]) == doctest::Approx(1.0));
  }
  CHECK(faces == 16);
  // The tank floor's wall layer below the floe faces up.
  const auto pos = store.column<Position>();
  const auto tank_wall = store.range(ParticleKind::Wall);
  int floor_faces = 0;
  for (Index i = tank_wall.begin; i < tank_wall.end; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (pos[si].z() < 0 && pos[si].x() > 0.02 && pos[si].x() < 0.08 && pos[si].y() > 0.02 && pos[si].y() < 0.08) {
      CHECK(face[si] == 1);
      CHECK(normal[si].z() == doctest::Approx(1.0));
      ++floor_faces;
    }
  }
  CHECK(floor_faces == 144);
}

TEST_CASE("DemContact.hertz_impact_duration_within_5_percent_and_rebound_within_0.02_of_damped_hertz") {
  const double m = 868.0 * 0.02 * 0.02 * 0.015, pairs = 16.0, l_kl = 0.5 * kL0;
  for (double xi : {0.0, 0.05, 0.2, 0.4})
    for (double v : {0.2, 1.0, 3.0}) {
      const Impact r = impact(xi, v, 1.25e-4);
      const double alpha = std::sqrt(4.5) * xi;
      const double m_kl = m / pairs;
      const double t_c0 = 2.87 * std::pow(m_kl * m_kl / (l_kl * kPairModulus * kPairModulus * v), 0.2);
      const double t_c = t_c0 * hertz_table(alpha, 2) / hertz_table(0.0, 2);
      const double e = hertz_table(alpha, 1);
      CAPTURE(xi);
      CAPTURE(v);
      MESSAGE(fmt::format("xi_n {} v {} m/s: t_c {:.4e} s (Hertz {:.4e}, {:+.2f} %), e {:.4f} (damped Hertz {:.4f}, closed form {:.4f}), "
                          "{} sub-steps per step",
                          xi, v, r.t_c, t_c, 100 * (r.t_c / t_c - 1), r.e, e,
                          std::exp(-M_PI * alpha / std::sqrt(5 - alpha * alpha)), r.max_substeps));
      CHECK(std::abs(r.t_c / t_c - 1.0) < 0.05);
      CHECK(std::abs(r.e - e) < 0.02);
    }
}

TEST_CASE("DemContact.subcycled_impact_rebounds_as_one_stepped_at_the_substep") {
  const Impact sub = impact(0.05, 1.0, 1e-4);
  REQUIRE(sub.max_substeps > 10);
  // The same impact with the outer step equal to (a bit under) the Eq. 33 sub-step: one
  // sub-step per step.
  const Impact direct = impact(0.05, 1.0, 0.95 * sub.substep);
  MESSAGE(fmt::format("sub-cycled ({} sub-steps of {:.3g} s): e = {:.5f}; dt_f = dt_s: e = {:.5f} ({} sub-steps per step)",
                      sub.max_substeps, sub.substep, sub.e, direct.e, std::max(1L, direct.max_substeps)));
  CHECK(direct.max_substeps <= 1);
  CHECK(std::abs(sub.e / direct.e - 1.0) < 0.01);
  CHECK(std::abs(sub.t_c / direct.t_c - 1.0) < 0.02);
}

TEST_CASE("DemContact.no_contact_means_one_substep_and_no_contact_work") {
  auto sim = floe_test::load_text(box_scene(0.02, 1.25e-4, "[0.0, 0.0, -9.81]", "[0.05, 0.05, 0.06]", "", 0.05));
  auto& clock = sim->resources().get<Clock>();
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    CHECK(sim->diagnostics().get("dem_substeps", -1) == 1.0);
  }
  CHECK(sim->diagnostics().get("dem_pairs", 0.0) == 0.0);
  // Free fall: z = z0 - g t^2 / 2 to the symplectic-Euler error g dt t / 2.
  const auto& b = sim->resources().get<BodyStore>().bodies.back();
  CHECK(std::abs(b.com.z() - (0.06 - 0.5 * 9.81 * clock.time * clock.time)) < 0.5 * 9.81 * 1.25e-4 * clock.time + 1e-12);
}

TEST_CASE("DemContact.slides_at_g_sin_minus_mu_cos_above_the_friction_angle_and_sticks_below") {
  auto tilted = [](double deg) {
    const double t = deg * M_PI / 180.0;
    return fmt::format("[{}, 0.0, {}]", 9.81 * std::sin(t), -9.81 * std::cos(t));
  };
  // 30 deg > atan(0.412) = 22.4 deg. Floe resting on the floor (it spans z = 0 to 0.015 m).
  auto slide = floe_test::load_text(box_scene(0.6, 1.25e-4, tilted(30), "[0.03, 0.05, 0.0075]", "", 0.05, 0.4) +
                                    "[[observable]]\ntype = \"slide_accel\"\nname = \"a\"\ndirection = [1.0, 0.0, 0.0]\n"
                                    "t_begin = 0.3\nt_end = 0.6\n");
  const auto s = floe_test::run_and_observe(*slide, 0.01);
  const double a = s.values.at("a").back();
  const double expected = 9.81 * (std::sin(M_PI / 6) - 0.412 * std::cos(M_PI / 6));
  MESSAGE(fmt::format("30 deg: a = {:.4f} m/s^2, g (sin - mu cos) = {:.4f} m/s^2 ({:+.2f} %)", a, expected, 100 * (a / expected - 1)));
  CHECK(std::abs(a / expected - 1.0) < 0.02);

  // 15 deg < friction angle: stays put (the literal Eq. 24 would let it creep at ~0.1 m/s).
  auto stick = floe_test::load_text(box_scene(1.0, 1.25e-4, tilted(15), "[0.03, 0.05, 0.0075]", "", 0.05, 0.4) +
                                    "[[observable]]\ntype = \"drift\"\nname = \"drift\"\n");
  const auto k = floe_test::run_and_observe(*stick, 0.01);
  const double drift = k.values.at("drift").back();
  MESSAGE(fmt::format("15 deg: drift over 1 s = {:.3e} m = {:.2e} l0", drift, drift / kL0));
  CHECK(drift < 0.01 * kL0);
}

TEST_CASE("DemContact.floe_floe_collision_keeps_momentum_and_angular_momentum") {
  // Zero gravity, no walls nearby: an off-centre oblique hit of two unequal floes, B turned.
  const std::string scene = fmt::format(R"(
dimension = 3
spacing = {}
end_time = 0.03
solver = "dem"
gravity = [0.0, 0.0, 0.0]
[domain]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 1.0]
[[floe]]
label = "A"
size = [0.03, 0.03, 0.015]
centre = [0.0, 0.0, 0.0]
density = 868.0
material = "pp"
velocity = [0.8, 0.1, 0.0]
angular_velocity = [0.0, 0.0, 2.0]
[[floe]]
label = "B"
size = [0.02, 0.04, 0.015]
centre = [0.03, 0.012, 0.004]
rotation_deg = [0.0, 0.0, 20.0]
density = 500.0
material = "pp"
{})",
                                        kL0, materials(0.1, false));
  auto sim = floe_test::load_text(scene);
  auto& bodies = sim->resources().get<BodyStore>().bodies;
  auto momentum = [&] {
    Vec3 p = Vec3::Zero(), l = Vec3::Zero();
    for (const auto& b : bodies) p += b.mass * b.velocity, l += b.com.cross(b.mass * b.velocity) + b.angular_momentum;
    return std::pair{p, l};
  };
  const auto [p0, l0] = momentum();
  auto& clock = sim->resources().get<Clock>();
  double touched = 0;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    touched = std::max(touched, sim->diagnostics().get("dem_pairs", 0.0));
  }
  const auto [p1, l1] = momentum();
  REQUIRE(touched > 0);                                                    // they did collide
  CHECK((bodies[1].velocity - Vec3::Zero()).norm() > 0.05);               // B was set moving
  MESSAGE(fmt::format("|dp|/|p| = {:.2e}, |dL|/|L| = {:.2e}", (p1 - p0).norm() / p0.norm(), (l1 - l0).norm() / l0.norm()));
  CHECK((p1 - p0).norm() < 1e-12 * p0.norm());
  CHECK((l1 - l0).norm() < 1e-10 * l0.norm());
}

TEST_CASE("DemContact.a_2d_slice_lands_like_the_3d_contact_it_cuts") {
  // 2D: mass and force per metre of depth; each pair stands for 1/l0 pairs per metre, so the
  // Hertz time uses m_kl = (m per metre) l0 / N with N the bottom particles of the section.
  auto sim = floe_test::load_text(fmt::format(R"(
dimension = 2
spacing = {}
end_time = 0.1
solver = "dem"
[time]
dt = 1.25e-4
[domain]
min = [-0.05, -0.05]
max = [0.20, 0.20]
[[tank]]
label = "tank"
min = [0.0, 0.0]
max = [0.15, 0.15]
material = "plexiglass"
[[floe]]
label = "F"
size = [0.0725, 0.0195]
centre = [0.075, 0.03]
density = 868.0
material = "pp"
{}
[[observable]]
type = "rebound_ratio"
name = "e"
[[observable]]
type = "contact_time"
name = "t_c"
)",
                                              kL0, materials(0.05)));
  const double mass = sim->resources().get<BodyStore>().bodies.back().mass;  // kg per metre
  auto& clock = sim->resources().get<Clock>();
  while (clock.time < clock.end_time - 1e-12) sim->step();
  sim->observe();
  std::map<std::string, double> o;
  for (const auto& [n, v] : sim->resources().get<Observables>().values) o[n] = v;
  const double pairs = 14.0, v = std::sqrt(2 * 9.81 * 0.02), alpha = std::sqrt(4.5) * 0.05;
  const double m_kl = mass * kL0 / pairs;
  const double t_c = 2.87 * std::pow(m_kl * m_kl / (0.5 * kL0 * kPairModulus * kPairModulus * v), 0.2) * hertz_table(alpha, 2) /
                     hertz_table(0.0, 2);
  MESSAGE(fmt::format("2D drop: e = {:.4f} (damped Hertz {:.4f}), t_c = {:.4e} s (Hertz {:.4e} s, {:+.2f} %)", o["e"],
                      hertz_table(alpha, 1), o["t_c"], t_c, 100 * (o["t_c"] / t_c - 1)));
  CHECK(std::abs(o["t_c"] / t_c - 1) < 0.05);
  CHECK(std::abs(o["e"] - hertz_table(alpha, 1)) < 0.02);
}

// A held floe (`fixed = true`) is a fixed solid for the contact model as well as for the fluid:
// a free floe dropped on it comes to rest on its top face (before this was fixed, the held
// floe's wall particles were in no contact search and the free floe fell through it to the
// tank floor).
TEST_CASE("DemContact.a_free_floe_lands_and_rests_on_a_held_floe") {
  const std::string held = "\n[[floe]]\nlabel = \"H\"\nsize = [0.04, 0.04, 0.015]\ncentre = [0.05, 0.05, 0.0075]\n"
                           "density = 868.0\nmaterial = \"pp\"\nfixed = true\n";
  // F (1.5 cm high) 2 mm above H's top (z = 0.015 m), released at rest.
  auto sim = floe_test::load_text(box_scene(0.3, 1.25e-4, "[0.0, 0.0, -9.81]", "[0.05, 0.05, 0.0245]", "", 0.05) + held);
  const auto& bodies = sim->resources().get<BodyStore>().bodies;
  const auto& f = bodies[bodies.size() - 2];
  REQUIRE(f.label == "F");
  REQUIRE(bodies.back().motion == BodyMotion::Fixed);
  auto& clock = sim->resources().get<Clock>();
  while (clock.time < clock.end_time - 1e-12) sim->step();
  // At rest on H: F's centre 0.75 cm above H's top face, to the Hertz overlap (~1e-7 m).
  MESSAGE(fmt::format("F at rest: z = {:.5f} m (on H: 0.02250 m, on the floor: 0.00750 m), |v| = {:.2e} m/s", f.com.z(),
                      f.velocity.norm()));
  CHECK(std::abs(f.com.z() - 0.0225) < 0.05 * kL0);
  CHECK(f.velocity.norm() < 1e-3);
  CHECK(bodies.back().com.z() == 0.0075);  // the held floe did not move
}

// The tangential spring of Eq. 22 at rest: a floe on a 5 deg slope (below the friction angle,
// so every pair sticks, including the least loaded row) holds its weight's slope component on
// the 16 springs of its bottom face. In equilibrium each spring is stretched by
//   s = m g sin(5 deg) / (16 k_t),  k_t = 2/7 k_n sqrt(l0) = 2/7 (4/3 E_kl sqrt(l0/2)) sqrt(l0),
// the paper's Eq. 22 with its l0 (a k_t with sqrt(l_kl) = sqrt(l0/2) instead would stretch the
// springs sqrt(2) = 1.41 times as far). The floe slips a little while the contact builds up
// (no normal force, no friction), so the stretch is read from the contact's spring state, not
// from the floe's displacement.
TEST_CASE("DemContact.static_friction_spring_has_the_stiffness_of_eq22") {
  const double t = 5.0 * M_PI / 180.0;
  auto sim = floe_test::load_text(
      box_scene(0.1, 1.25e-4, fmt::format("[{}, 0.0, {}]", 9.81 * std::sin(t), -9.81 * std::cos(t)), "[0.03, 0.05, 0.0075]", "", 0.05, 0.4));
  const auto& body = sim->resources().get<BodyStore>().bodies.back();
  auto& clock = sim->resources().get<Clock>();
  while (clock.time < clock.end_time - 1e-12) sim->step();
  const auto& cand = sim->resources().get<systems::ContactCandidates>();
  double s = 0.0, sideways = 0.0;
  int stretched = 0;
  for (const Vec3& spring : cand.tangential)
    if (spring.squaredNorm() > 0.0) s += spring.x(), sideways += std::abs(spring.y()), ++stretched;
  REQUIRE(stretched == 16);
  s /= stretched;  // along the pull: the spring force F_L = -k_t delta_t holds the floe back
  const double k_t = 2.0 / 7.0 * (4.0 / 3.0 * kPairModulus * std::sqrt(0.5 * kL0)) * std::sqrt(kL0);
  const double expected = body.mass * 9.81 * std::sin(t) / (16.0 * k_t);
  MESSAGE(fmt::format("spring stretch {:.4e} m, m g sin / (16 k_t) = {:.4e} m ({:+.2f} %); floe speed {:.1e} m/s", s, expected,
                      100 * (s / expected - 1), body.velocity.norm()));
  CHECK(body.velocity.norm() < 1e-6);  // at rest: no dashpot force
  CHECK(std::abs(s / expected - 1.0) < 0.02);
  CHECK(sideways < 1e-6 * std::abs(s) * stretched);
}

// A spring carried into a turned tangent plane keeps its length (and so its force): the plain
// projection would shorten it by cos(turn) at every sub-step in which the normal turns.
TEST_CASE("DemContact.tangential_spring_keeps_its_length_when_the_normal_turns") {
  const Vec3 n0(0.0, 0.0, 1.0);
  Vec3 spring(3e-7, -1e-7, 0.0);
  const double length = spring.norm();
  // Turn the normal by 1 degree per sub-step about a tilted axis, 60 times (60 degrees).
  const Eigen::AngleAxisd turn(M_PI / 180.0, Vec3(1.0, 2.0, 0.5).normalized());
  Vec3 n = n0, plain = spring;
  for (int i = 0; i < 60; ++i) {
    n = (turn * n).normalized();
    systems::dem::carry_spring_to_tangent_plane(spring, n);
    plain -= plain.dot(n) * n;
    CHECK(std::abs(spring.dot(n)) < 1e-12 * length);
  }
  CHECK(spring.norm() == doctest::Approx(length).epsilon(1e-12));
  MESSAGE(fmt::format("after 60 one-degree turns: carried {:.6e} m, projected only {:.6e} m (of {:.6e} m)", spring.norm(),
                      plain.norm(), length));
  CHECK(plain.norm() < 0.999 * length);  // what the rescaling prevents
  // A spring along the new normal has no tangential part: it becomes zero.
  Vec3 along = 2e-7 * n;
  systems::dem::carry_spring_to_tangent_plane(along, n);
  CHECK(along.norm() == 0.0);
}

// The same through dem/contact_force itself (the test above drives the helper only: with the
// helper's call in contact_force removed, the whole suite passed). Two 4 x 4 x 3 floes, one on
// the other, overlapping by 0.05 l0, without gravity; the upper one slides by v dt along x for
// one step, which stretches the springs of its contacts (they stick: |F_L| is ~1e-3 of
// mu |F_n|). Then the pair, at rest, is turned rigidly about the contact by 1 degree a step,
// 30 times: the contact normal turns with it, and each stored spring must turn too, staying in
// the tangent plane at its length. Checked: with the carry's call removed from contact_force the
// springs keep their world direction (after 30 degrees half their length lies along the normal)
// and this test fails.
TEST_CASE("DemContact.contact_force_carries_a_sticking_spring_when_the_pair_turns") {
  const double l0 = 0.005, overlap = 0.05 * l0;
  floe_test::SystemFixture f(3, l0, "[material.pp]\nyoungs_modulus = 3.3e9\npoisson_ratio = 0.40\nfriction = 0.412\n",
                             Vec3::Zero());
  const Vec3 size(4 * l0, 4 * l0, 3 * l0);
  const double mass = 868.0 * size.prod();
  const Vec3 lower_centre(0.0, 0.0, 0.0), upper_centre(0.0, 0.0, 3 * l0 - overlap);
  f.add_floe("lower", lower_centre, mass, size);
  f.add_floe("upper", upper_centre, mass, size);
  for (auto& b : f.description().bodies) b.material = "pp";
  std::vector<floe_test::FixtureParticle> particles;
  for (int body = 0; body < 2; ++body)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 3; ++k) {
          const Vec3 offset((i - 1.5) * l0, (j - 1.5) * l0, (k - 1.0) * l0);
          const bool shell = i == 0 || i == 3 || j == 0 || j == 3 || k == 0 || k == 2;
          floe_test::FixtureParticle p;
          p.r = (body == 0 ? lower_centre : upper_centre) + offset, p.offset = offset, p.body = body;
          p.kind = shell ? ParticleKind::FloeWall : ParticleKind::FloeInner;
          particles.push_back(p);
        }
  f.set_particles(particles);
  for (auto& b : f.bodies().bodies) b.inertia_body = Mat3::Identity() * mass * l0 * l0;
  f.add("dem/contact_search");
  f.add("dem/contact_force");
  const double dt = 1e-5, v = 0.01;
  f.resources().get<Clock>().dt = dt;
  auto& vel = f.store().column<Velocity>();
  auto& pos = f.store().column<Position>();
  auto& bodies = f.bodies().bodies;
  for (auto i : bodies[1].particles) vel[as_size(i)] = Vec3(v, 0.0, 0.0);
  bodies[1].velocity = Vec3(v, 0.0, 0.0);
  f.run(0.0);
  const auto& cand = f.resources().get<systems::ContactCandidates>();
  // The stretched springs after the slide: v dt along x for the upper floe's slots, -v dt for
  // the lower's (the spring is of k's motion relative to its partner).
  std::vector<double> length(cand.tangential.size(), 0.0);
  int stretched = 0;
  for (std::size_t s = 0; s < cand.tangential.size(); ++s)
    if (cand.tangential[s].norm() > 0.0) length[s] = cand.tangential[s].norm(), ++stretched;
  MESSAGE(fmt::format("slots {}, active pairs {}, stretched {}", cand.slots.size(),
                      f.resources().get<systems::ContactLog>().active_pairs, stretched));
  REQUIRE(stretched >= 16);  // every pair of the 4 x 4 contact patch, from one side or both
  for (auto i : bodies[1].particles) vel[as_size(i)] = Vec3::Zero();
  bodies[1].velocity = Vec3::Zero();
  // Turn the pair about the contact's centre by 1 degree about y, 30 times.
  const Vec3 centre(0.0, 0.0, 1.5 * l0 - 0.5 * overlap);
  const Eigen::AngleAxisd turn(M_PI / 180.0, Vec3::UnitY());
  Mat3 total = Mat3::Identity();
  double worst_normal = 0.0, worst_length = 0.0;
  for (int step = 1; step <= 30; ++step) {
    for (auto& b : bodies) {
      b.com = centre + turn * (b.com - centre);
      b.orientation = (Eigen::Quaterniond(turn) * b.orientation).normalized();
      for (auto i : b.particles) pos[as_size(i)] = centre + turn * (pos[as_size(i)] - centre);
    }
    total = turn.toRotationMatrix() * total;
    f.run(step * dt);
    const Vec3 n = total * Vec3::UnitZ();  // the turned contact normal (of the flat patch)
    for (std::size_t s = 0; s < cand.tangential.size(); ++s) {
      if (length[s] == 0.0) continue;
      const Vec3& spring = cand.tangential[s];
      worst_normal = std::max(worst_normal, std::abs(spring.dot(n)) / length[s]);
      worst_length = std::max(worst_length, std::abs(spring.norm() / length[s] - 1.0));
    }
  }
  MESSAGE(fmt::format("{} springs over 30 one-degree turns: largest part along the normal {:.2e}, largest change of length {:.2e}",
                      stretched, worst_normal, worst_length));
  CHECK(worst_normal < 1e-9);
  CHECK(worst_length < 1e-9);
}
