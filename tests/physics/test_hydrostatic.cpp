// SPDX-License-Identifier: MIT
// Hydrostatic tank (2D): after the start-up transient the bed pressure averages rho g h and the
// fluid volume is kept. Reference: p = rho g h = 1000 x 9.81 x 0.15 = 1471.5 Pa
// (../shared/validation/analytic_hydrostatic_pressure_h0_0.15m.csv).
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

TEST_CASE("Hydrostatic.bed_pressure_within_2_percent_of_rho_g_h_and_volume_within_1_percent") {
  auto sim = floe_test::load_scene("hydrostatic_2d.toml", {"end_time=2.0"});
  const auto s = floe_test::run_and_observe(*sim, 0.01);
  // Average over [1, 2] s: the column still rings (its gamma-relaxed compressibility, period
  // ~0.1 s), so a single sample is not the hydrostatic value; a one-second mean is.
  double sum = 0.0, vol = 0.0, spread = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] > 1.0) sum += s.values.at("p_bed_Pa")[i], vol = std::max(vol, std::abs(s.values.at("volume_error")[i])),
      spread = std::max(spread, s.values.at("volume_error_abs")[i]), ++n;
  REQUIRE(n > 50);
  const double p = sum / n, ref = 1000.0 * 9.81 * 0.15;
  MESSAGE("mean bed pressure over [1, 2] s: " << p << " Pa (rho g h = " << ref << " Pa), max |volume error| " << vol
                                                 << ", max mean |n/n0 - 1| " << spread);
  // 2 %: the tolerance. The discretisation puts P = 0 at the top particle centres, half a
  // spacing below the true surface: -0.5 l0 / h = -1.7 % at l0 = 5 mm, so this is a real bound.
  CHECK(std::abs(p / ref - 1.0) < 0.02);
  CHECK(vol < 0.01);
  // The mean of n0/n - 1 lets compression near the bed cancel expansion near the surface; the
  // mean of |n/n0 - 1| cannot (measured 0.7 % against a mean of -0.08 % at 5 mm). A still tank
  // whose particles sat 2 % off n0 on average would be a disordered lattice, not a compressed one.
  CHECK(spread >= vol);
  CHECK(spread < 0.02);
}
