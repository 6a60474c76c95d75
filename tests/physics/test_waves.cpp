// SPDX-License-Identifier: MIT
// A short wave flume against linear wave theory (the CI version of scenes/wave_flume_2d.toml;
// the long runs are in docs/waves.md): a piston paddle asked for H = 5 cm, T = 1.1 s in
// h = 0.3 m (kh = 1.2) at l0 = 1 cm, with a damping zone one wavelength long. One wavelength
// from the paddle, over seven periods of the steady train (6.4-14.2 s: the ramp's end, started
// at 1 + 3.3 s, passes the gauge at 5.8 s travelling at the group speed 1.03 m/s):
//  - the wavelength, from the phase lag between two gauges half a wavelength apart, is that of
//    Stokes' third-order dispersion relation within 3 % (the linear one is 1.1 % shorter at
//    ka = 0.1, kh = 1.2; the shallow-water speed sqrt(g h) would give +20 %). Half a wavelength
//    apart, a reflected wave puts the same phase error on both gauges (a partial standing wave's
//    pattern repeats every lambda / 2), so the zone's reflection drops out of the lag; the 3 %
//    holds the closed flume's return current (-0.5 % on the phase speed), the bed's position
//    between the fluid's first layer and the wall's (h known to l0 / 2: +-0.6 % on lambda) and
//    the gauge's staircase of l0 = H / 5.
//  - the period is the paddle's within 1 % (the issue's bound; linear theory conserves it). At
//    this spacing one wave's up-crossing period scatters by +-5 % about T (the gauge's steps,
//    the free second harmonic a first-order paddle sheds), so the mean of the three periods
//    to 9.8 s (two complete waves) is not known to 1 %; the mean of six is (-0.7 % for the
//    piston, +0.8 % for the flap, with the gauges' dead band), which sets the run's length;
//  - the height is the target within 15 %: 5 particles per H here, half the usual rule, and the
//    gauge reads a crest or trough to about l0 / 2 = 10 % of H (docs/waves.md measures +2.5 % at
//    1 lambda at this spacing over a later window); a stroke from the flap's transfer function
//    (H/S = 0.64 against the piston's 1.16 at kh = 1.2) would make the wave 1.8 times too high.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/observe/wave_record.hpp"
#include "systems/waves/wave_theory.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace {
constexpr double kPi = std::numbers::pi;

const char* kShortFlume = R"(dimension = 2
spacing = 0.01
end_time = 14.2
gravity = [0.0, -9.81]
[domain]
min = [-0.05, -0.05]
max = [4.25, 0.55]
[time]
courant = 0.2
max_velocity = 2.0
[system."mps/correction"]
settle_time = 1.0
[[tank]]
min = [0.0, 0.0]
max = [4.2, 0.45]
[[fluid_block]]
min = [0.1, 0.0]
max = [4.2, 0.3]
[[wavemaker]]
x = 0.1
height = 0.05
period = 1.1
ramp_periods = 3
start_time = 1.0
[[damping_zone]]
x_start = 2.6
x_end = 4.2
[[observable]]
type = "water_level"
name = "eta1"
x = 1.67
[[observable]]
type = "water_level"
name = "eta2"
x = 2.457
[[observable]]
type = "wave_height"
name = "H"
x = 1.67
t_start = 6.4
[[observable]]
type = "wave_period"
name = "T"
x = 1.67
t_start = 6.4
[[observable]]
type = "water_level"
name = "eta1_column"
x = 1.67
method = "column"
[[observable]]
type = "wave_height"
name = "H_column"
x = 1.67
t_start = 6.4
method = "column"
)";
std::string with_flap() {
  std::string scene = kShortFlume;
  const std::string at = "[[wavemaker]]\n";
  scene.replace(scene.find(at), at.size(), at + "type = \"flap\"\n");
  return scene;
}

/// The period and the zero-up-crossing height one wavelength out, against the paddle's
/// T = 1.1 s and H = 5 cm: the bounds of the header (1 % and 15 %).
void check_period_and_height(const floe_test::Series& s) {
  const double measured_period = s.values.at("T").back(), measured_height = s.values.at("H").back();
  CAPTURE(measured_period);
  CAPTURE(measured_height);
  CHECK(std::abs(measured_period / 1.1 - 1.0) < 0.01);
  CHECK(std::abs(measured_height / 0.05 - 1.0) < 0.15);
}
}  // namespace

TEST_CASE("Waves.a_piston_makes_the_wave_linear_theory_asks_for") {
  auto sim = floe_test::load_text(kShortFlume);
  const auto s = floe_test::run_and_observe(*sim, 0.01);
  const double period = 1.1, omega = 2.0 * kPi / period, h = 0.3, target_h = 0.05;
  const double lambda = 2.0 * kPi / systems::waves::stokes3_wavenumber(omega, h, target_h, 9.81);
  systems::observe::WaveRecord g1, g2;
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] >= 6.4 - 1e-9) g1.add(s.t[i], s.values.at("eta1")[i]), g2.add(s.t[i], s.values.at("eta2")[i]);
  // eta ~ cos(omega t - k x): the far gauge lags by k dx.
  const double lag = std::arg(systems::observe::harmonic(g1, omega) / systems::observe::harmonic(g2, omega));
  const double dx = 2.457 - 1.67;
  const double measured_lambda = 2.0 * kPi * dx / (lag < 0.0 ? lag + 2.0 * kPi : lag);
  CAPTURE(lambda);
  CAPTURE(measured_lambda);
  CHECK(std::abs(measured_lambda / lambda - 1.0) < 0.03);
  check_period_and_height(s);
  // The column gauge: in the still water at the first sample it reads the 30 layers of l0 the
  // block holds (0.3 m) within 1 % (a wrong hat normalisation or particle volume would read a
  // multiple of it; the fluid's first settling moves it by well under a layer), and its height
  // keeps the top gauge's 15 % bound.
  const double still = s.values.at("eta1_column").front(), column_height = s.values.at("H_column").back();
  CAPTURE(still);
  CAPTURE(column_height);
  CHECK(std::abs(still / h - 1.0) < 0.01);
  CHECK(std::abs(column_height / target_h - 1.0) < 0.15);
}

// The same flume with a flap hinged on the bed: Biesel's flap function asks for a stroke of
// 7.8 cm at the still water level (H/S = 0.64), a turn of 7.4 degrees. Its wave must have the
// same height and period within the same bounds: a flap moved with the piston's stroke (4.3 cm)
// would make a wave 0.55 times too low, a piston's motion with the flap's stroke one 1.8 times
// too high.
TEST_CASE("Waves.a_flap_makes_the_wave_linear_theory_asks_for") {
  auto sim = floe_test::load_text(with_flap());
  check_period_and_height(floe_test::run_and_observe(*sim, 0.01));
}

// A 3D paddle's foot at l0 = 1 cm: the fluid's corner particle in front of a solid standing on
// the bed must stay in the water. Before dry walls took no pressure (mps/free_surface's
// wet_walls_only), the paddle's dry back (2 l0 behind its face, at P = 0) and its bottom row and
// the bed under it (wall particles with no water, at the Laplacian's average between wet and
// dry) held the face's and the bed's pressure below the water's; through P^_i the corner
// particle was drawn into the corner between face and bed, and leaked under the paddle:
//  - at rest, at dt = 1 ms, 4 particles below the bed within 0.1 s (0.3 s checked here);
//  - moving, at dt = 0.5 ms (the 3D wave scenes' step), the first below the bed at 2 s, behind
//    the paddle at 3 s, and 6 behind it by 5 s (floe_in_waves_3d then lost particles through
//    the bed).
// Half a millimetre below the bed's wall particles' centres is already inside the wall.
namespace {
std::string mini_flume_3d(double max_velocity, double start_time, double end_time) {
  return fmt::format(R"(dimension = 3
spacing = 0.01
end_time = {}
gravity = [0.0, 0.0, -9.81]
[domain]
min = [-0.05, -0.05, -0.05]
max = [0.65, 0.1, 0.3]
[time]
courant = 0.2
max_velocity = {}
[[tank]]
min = [0.0, 0.0, 0.0]
max = [0.6, 0.05, 0.2]
[[fluid_block]]
min = [0.1, 0.0, 0.0]
max = [0.6, 0.05, 0.15]
[[wavemaker]]
label = "paddle"
x = 0.1
height = 0.03
period = 0.777
start_time = {}
)",
                     end_time, max_velocity, start_time);
}

/// Runs the mini flume to its end, checking at every 0.05 s that no fluid particle is below the
/// bed or behind the paddle's back face; returns how many were, at worst.
int worst_leak(engine::Simulation& sim, double end_time) {
  const double l0 = 0.01;
  const auto& bodies = sim.resources().get<engine::BodyStore>().bodies;
  std::int32_t paddle = -1;
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].label == "paddle") paddle = static_cast<std::int32_t>(b);
  REQUIRE(paddle >= 0);
  int worst = 0;
  for (double next = 0.05; next <= end_time + 1e-9; next += 0.05) {
    while (sim.resources().get<engine::Clock>().time < next - 1e-9) sim.step();
    const auto& pos = sim.store().column<engine::Position>();
    const auto& body = sim.store().column<engine::BodyId>();
    const auto walls = sim.store().range(systems::ParticleKind::Wall, systems::ParticleKind::Dummy);
    double back = 1e300;
    for (engine::Index i = walls.begin; i < walls.end; ++i)
      if (body[static_cast<std::size_t>(i)] == paddle) back = std::min(back, pos[static_cast<std::size_t>(i)].x());
    const auto fluid = sim.store().range(systems::ParticleKind::Fluid);
    int leaked = 0;
    for (engine::Index i = fluid.begin; i < fluid.end; ++i) {
      const engine::Vec3& r = pos[static_cast<std::size_t>(i)];
      leaked += r.z() < 0.0 || r.x() < back + 0.5 * l0;
    }
    worst = std::max(worst, leaked);
  }
  return worst;
}
}  // namespace

TEST_CASE("Waves.a_3d_paddle_at_rest_keeps_the_water_in_front_of_its_foot") {
  auto sim = floe_test::load_text(mini_flume_3d(2.0, 5.0, 0.3));
  CHECK(worst_leak(*sim, 0.3) == 0);
}

TEST_CASE("Waves.a_3d_paddle_making_waves_keeps_the_water_in_front_of_its_foot") {
  auto sim = floe_test::load_text(mini_flume_3d(4.0, 0.3, 4.0));
  CHECK(worst_leak(*sim, 4.0) == 0);
}
