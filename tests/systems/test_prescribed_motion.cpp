// SPDX-License-Identifier: MIT
// motion/prescribed with a gate history (a [[solid_box]]'s velocity_history or position_history)
// on the paper's case 1 in 2D at 5 mm: a table holding the paper's constant 0.4 m/s gives the
// same digits as `velocity` with motion_start/motion_end (every particle, every bit); a variable
// speed moves the gate to where the table's closed-form integral says; a position history read
// from a CSV file moves it along the cubic through the file's points.
// A flap paddle turns rigidly about its hinge.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/waves/wave_theory.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>

using namespace engine;

namespace {

const std::string kConstantGate =
    "velocity = [0, 0.4]\nmotion_start = 0.0\ntravel = 0.30          # lifted until its bottom clears the 0.30 m walls (t = 0.75 s at 0.4 m/s; at any speed the ensemble draws)\n";

/// scenes/paper_case1_2d.toml with its gate's motion replaced by `motion` (TOML lines).
std::string case1_2d_with_gate(const std::string& motion) {
  std::string text = floe_test::read_file(std::string(FLOE_SOURCE_DIR) + "/scenes/paper_case1_2d.toml");
  const auto at = text.find(kConstantGate);
  REQUIRE(at != std::string::npos);
  return text.replace(at, kConstantGate.size(), motion);
}

const Body& gate_of(Simulation& sim) {
  for (const auto& b : sim.resources().get<BodyStore>().bodies)
    if (b.label == "gate") return b;
  FAIL("no gate");
  throw;
}

/// How far every gate particle has moved in z since `start` (they all move alike: checked);
/// checks that none moved in x.
double gate_rise(Simulation& sim, const std::vector<Vec3>& start) {
  const Body& gate = gate_of(sim);
  const auto& pos = sim.store().column<Position>();
  const auto first = static_cast<std::size_t>(gate.particles.front());
  const double rise = pos[first].z() - start[first].z();
  for (Index i : gate.particles) {
    const auto si = static_cast<std::size_t>(i);
    CHECK(pos[si].x() == start[si].x());
    CHECK(pos[si].z() - start[si].z() == doctest::Approx(rise).epsilon(1e-12));
  }
  return rise;
}

void step_to(Simulation& sim, double t_end) {
  while (sim.resources().get<Clock>().time < t_end) sim.step();
}

}  // namespace

TEST_CASE("PrescribedMotion.a_constant_velocity_history_gives_the_digits_of_a_constant_velocity") {
  const std::vector<std::string> set{"spacing=0.005"};
  auto constant = floe_test::load_text(case1_2d_with_gate(kConstantGate), set);
  auto table = floe_test::load_text(case1_2d_with_gate("velocity_history = [[0.0, 0.0, 0.4], [0.75, 0.0, 0.4]]\n"), set);
  for (int n = 0; n < 150; ++n) constant->step(), table->step();  // 0.06 s: the wave is out, the floes move
  CHECK(table->resources().get<Clock>().time == constant->resources().get<Clock>().time);
  const auto& a = constant->store().column<Position>();
  const auto& b = table->store().column<Position>();
  const auto& va = constant->store().column<Velocity>();
  const auto& vb = table->store().column<Velocity>();
  REQUIRE(a.size() == b.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += (a[i] != b[i]) + (va[i] != vb[i]);
  CHECK(differ == 0);
  const auto& fa = constant->resources().get<BodyStore>().bodies;
  const auto& fb = table->resources().get<BodyStore>().bodies;
  for (std::size_t k = 0; k < fa.size(); ++k) CHECK((fa[k].com - fb[k].com).norm() == 0.0);
}

TEST_CASE("PrescribedMotion.a_variable_speed_moves_the_gate_where_the_table_says") {
  // Accelerates at 16 m/s^2 to 0.8 m/s by 0.05 s, slows linearly to 0.2 m/s at 0.1 s and stops:
  // z = 8 t^2 while accelerating, 0.02 + 0.025 = 0.045 m in all (the closed-form integral).
  auto sim = floe_test::load_text(
      case1_2d_with_gate("velocity_history = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.8], [0.1, 0.0, 0.2]]\n"), {"spacing=0.005"});
  const auto start = sim->store().column<Position>();
  step_to(*sim, 0.03);
  const double t = sim->resources().get<Clock>().time;
  CHECK(gate_rise(*sim, start) == doctest::Approx(8.0 * t * t).epsilon(1e-10));
  // The particles move with the mean velocity of the step just taken: 16 (t - dt/2).
  const double dt = sim->resources().get<Clock>().dt;
  const auto& vel = sim->store().column<Velocity>();
  CHECK(vel[static_cast<std::size_t>(gate_of(*sim).particles.front())].z() == doctest::Approx(16.0 * (t - 0.5 * dt)).epsilon(1e-10));
  step_to(*sim, 0.12);
  CHECK(gate_rise(*sim, start) == doctest::Approx(0.045).epsilon(1e-10));
  CHECK(vel[static_cast<std::size_t>(gate_of(*sim).particles.front())].norm() == 0.0);  // at rest after the table
}

TEST_CASE("PrescribedMotion.a_position_history_from_a_csv_file_moves_the_gate_along_its_points") {
  // z(t) = A (1 - cos(pi t / T)) / 2 sampled every 10 ms into a CSV file with a header line and
  // a comment: at the points the gate is where the file says (to the sums' round-off), between
  // them within the cubic's error (MotionHistory tests: well under 1 % of A at this spacing).
  const double A = 0.02, T = 0.1;
  std::string csv = "# gate lift, tracked\nt, dx, dz\n";
  for (int k = 0; k <= 10; ++k)
    csv += fmt::format("{}, 0, {:.17g}\n", 0.01 * k, 0.5 * A * (1 - std::cos(std::numbers::pi * k / 10.0)));
  const std::string file = floe_test::write_temp("gate_lift.csv", csv);
  auto sim = floe_test::load_text(case1_2d_with_gate(fmt::format("position_history = \"{}\"\n", file)), {"spacing=0.005"});
  const auto start = sim->store().column<Position>();
  step_to(*sim, 0.05);
  const double t = sim->resources().get<Clock>().time;
  const double exact = 0.5 * A * (1 - std::cos(std::numbers::pi * t / T));
  CHECK(gate_rise(*sim, start) == doctest::Approx(gate_of(*sim).history.displacement(t).z()).epsilon(1e-12));
  CHECK(std::abs(gate_rise(*sim, start) - exact) < 0.002 * A);
  step_to(*sim, 0.15);
  CHECK(gate_rise(*sim, start) == doctest::Approx(A).epsilon(1e-12));
}

// The paper scenes' gate is lifted through a distance (`travel = 0.30`, the tank's wall
// height), not for a time: the ensemble that scales the gate's speed by up to +-10 % must still
// lift every member's gate clear of the tank. With `motion_end = 0.75` (before), the slowest
// member's gate (0.36 m/s) stopped with its lower edge at 0.27 m, inside the 0.30 m tank.
TEST_CASE("PrescribedMotion.the_paper_gate_clears_the_tank_at_every_speed_the_ensemble_draws") {
  for (const double speed : {0.36, 0.40, 0.44}) {
    CAPTURE(speed);
    auto sim = floe_test::load_scene("paper_case1_2d.toml", {"spacing=0.005", fmt::format("solid_box.0.velocity=[0, {}]", speed)});
    const Body& gate = gate_of(*sim);
    REQUIRE(gate.prescribed.size() == 1);
    const auto& seg = gate.prescribed.front();
    double bottom = 1e300;
    for (const auto i : gate.particles) bottom = std::min(bottom, sim->store().column<Position>()[as_size(i)].z());
    // The lowest particles' cells start on the bed (the gate's lower edge at z = 0, half a spacing
    // below their centres); the motion lifts that edge to the top of the 0.30 m walls.
    const double lift = seg.velocity.z() * (seg.t_end - seg.t_begin);
    CHECK(bottom - 0.0025 == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(lift == doctest::Approx(0.30).epsilon(1e-12));
    CHECK(seg.t_end == doctest::Approx(0.30 / speed).epsilon(1e-12));
  }
}

// A flap paddle ([[wavemaker]] type = "flap") turns about its hinge on the bed: after 1.4 s of
// its ramp every particle sits where the turn by theta(t) = atan(X(t) / h) about the hinge takes
// its place at rest (to 1e-9 m: the steps' turns add up in floating point), the angle coming
// from Biesel's flap function and the ramp in closed form here, not from the body's table.
namespace {
const char* kFlapFlume = R"(dimension = 2
spacing = 0.02
end_time = 2.0
gravity = [0.0, -9.81]
[domain]
min = [-0.05, -0.05]
max = [2.05, 0.55]
[time]
max_velocity = 2.0
[[tank]]
min = [0.0, 0.0]
max = [2.0, 0.45]
[[fluid_block]]
min = [0.2, 0.0]
max = [2.0, 0.3]
[[wavemaker]]
type = "flap"
x = 0.2
height = 0.05
period = 1.1
ramp_periods = 3
start_time = 0.2
)";

const Body& turning_body(Simulation& sim) {
  for (const auto& b : sim.resources().get<BodyStore>().bodies)
    if (b.turns()) return b;
  FAIL("no body turns");
  throw;
}
}  // namespace

TEST_CASE("PrescribedMotion.a_flap_turns_rigidly_about_its_hinge_to_the_angle_it_asks_for") {
  auto sim = floe_test::load_text(kFlapFlume);
  step_to(*sim, 1.6);
  const double t = sim->resources().get<Clock>().time, local = t - 0.2;
  const double omega = 2.0 * std::numbers::pi / 1.1, h = 0.3;
  const double k = systems::waves::wavenumber(omega, h, 9.81);
  const double stroke = 0.05 / systems::waves::flap_height_per_stroke(k * h);
  const double ramp = 0.5 * (1.0 - std::cos(std::numbers::pi * local / (3.0 * 1.1)));
  const double theta = std::atan(0.5 * stroke * ramp * std::sin(omega * local) / h);
  REQUIRE(std::abs(theta) > 0.02);  // well into the turn, not at a zero crossing
  const Body* paddle = &turning_body(*sim);
  CHECK(paddle->hinge.x() == 0.2);
  CHECK(paddle->hinge.z() == 0.0);
  const auto& pos = sim->store().column<Position>();
  const auto& rest = sim->store().column<BodyOffset>();  // from the hinge, at rest
  const Mat3 turn = Eigen::AngleAxisd(theta, Vec3::UnitY()).toRotationMatrix();
  double worst = 0.0;
  for (Index i : paddle->particles) {
    const auto si = static_cast<std::size_t>(i);
    worst = std::max(worst, (pos[si] - paddle->hinge - turn * rest[si]).norm());
  }
  CAPTURE(theta);
  CHECK(worst < 1e-9);
  CHECK(Eigen::AngleAxisd(paddle->orientation).angle() == doctest::Approx(std::abs(theta)).epsilon(1e-9));
}

// A flap driven by a stroke_history (a measured signal) sampled from the regular flap's own
// excursion X(t) = (S/2) r(t) sin(omega t) every T/64, from a CSV file: at 1.6 s its particles
// are where the regular flap's are, within the monotone cubic's error between the samples.
// Away from a turning point Fritsch & Carlson's slopes (the harmonic mean of the neighbouring
// secants) are second-order accurate; at a sample next to a crest of X they are set to zero
// where the true slope is up to A omega^2 dt, and a cubic Hermite piece moves by at most dt/4
// times its end slopes' error: the bound is A (omega dt)^2 / 4 = 0.24 % of the top's swing A.
TEST_CASE("PrescribedMotion.a_flap_driven_by_its_signal_moves_as_the_wave_it_samples") {
  auto regular = floe_test::load_text(kFlapFlume);
  const double period = 1.1, omega = 2.0 * std::numbers::pi / period, h = 0.3;
  const double stroke = 0.05 / systems::waves::flap_height_per_stroke(systems::waves::wavenumber(omega, h, 9.81) * h);
  std::string csv = "# the regular flap's excursion at the still water level\nt, X\n";
  for (int k = 0; k <= 64 * 2; ++k) {
    const double local = period * k / 64.0;
    const double ramp = local < 3.0 * period ? 0.5 * (1.0 - std::cos(std::numbers::pi * local / (3.0 * period))) : 1.0;
    csv += fmt::format("{:.17g}, {:.17g}\n", 0.2 + local, 0.5 * stroke * ramp * std::sin(omega * local));
  }
  const std::string file = floe_test::write_temp("flap_signal.csv", csv);
  std::string text = kFlapFlume;
  const std::string regular_keys = "height = 0.05\nperiod = 1.1\nramp_periods = 3\nstart_time = 0.2\n";
  REQUIRE(text.find(regular_keys) != std::string::npos);
  text.replace(text.find(regular_keys), regular_keys.size(), fmt::format("stroke_history = \"{}\"\n", file));
  auto driven = floe_test::load_text(text);
  step_to(*regular, 1.6), step_to(*driven, 1.6);
  const Body& a = turning_body(*regular);
  const Body& b = turning_body(*driven);
  REQUIRE(a.particles.size() == b.particles.size());
  const auto& pa = regular->store().column<Position>();
  const auto& pb = driven->store().column<Position>();
  double worst = 0.0;
  for (std::size_t k = 0; k < a.particles.size(); ++k)
    worst = std::max(worst, (pa[static_cast<std::size_t>(a.particles[k])] - pb[static_cast<std::size_t>(b.particles[k])]).norm());
  const double top_swing = 0.5 * stroke * 0.45 / h;  // the paddle's top, 0.45 m above the hinge
  const double step = omega * period / 64.0;
  CAPTURE(worst);
  CHECK(worst > 0.0);  // two different tables
  CHECK(worst < 0.25 * step * step * top_swing);
}
