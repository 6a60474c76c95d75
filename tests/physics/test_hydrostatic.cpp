// SPDX-License-Identifier: MIT
// Hydrostatic tank (2D): after the start-up transient the bed pressure averages rho g h and the
// fluid volume is kept. Reference: p = rho g h = 1000 x 9.81 x 0.15 = 1471.5 Pa
// (../shared/validation/analytic_hydrostatic_pressure_h0_0.15m.csv).
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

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
  // (A check that this mean is at least |mean of n0/n - 1| was an identity and is gone.)
  CHECK(spread < 0.02);
}

// The quiet start (mps/correction settle_time, outside the paper): a still tank released from
// its lattice with P = 0 rings, the bed pressure swinging +-25 % of rho g h at 0.1-0.2 s (2.5 mm)
// while the column compresses into its pressure. Damping the fluid's velocities for the first
// 0.1 s takes that ringing out: from t = 0.1 s on, every 0.1-s mean of the bed pressure is
// within 2 % of rho g h (the half-spacing surface offset is -0.8 % at 2.5 mm), and the spread
// of the samples at 0.1-0.2 s is no wider than the probe's steady scatter later (+-8 %: MPS
// pressure noise at a point, not the start). Without it the early spread is twice that.
TEST_CASE("Hydrostatic.quiet_start_puts_the_bed_pressure_within_2_percent_of_rho_g_h_from_0.1_s") {
  const double ref = 1000.0 * 9.81 * 0.15;
  struct Spread {
    std::vector<double> means;
    double early = 0.0, late = 0.0;
  };
  auto run = [&](bool quiet) {
    std::vector<std::string> over = {"spacing=0.0025", "end_time=0.6"};
    if (quiet) over.push_back("system.mps/correction.settle_time=0.1");
    auto sim = floe_test::load_scene("hydrostatic_2d.toml", over);
    const auto s = floe_test::run_and_observe(*sim, 0.005);
    Spread r;
    for (double a = 0.1; a < 0.55; a += 0.1) {
      double sum = 0.0, lo = 1e300, hi = -1e300;
      int n = 0;
      for (std::size_t i = 0; i < s.t.size(); ++i)
        if (s.t[i] >= a - 1e-9 && s.t[i] < a + 0.1 - 1e-9) {
          const double p = s.values.at("p_bed_Pa")[i] / ref - 1.0;
          sum += p, lo = std::min(lo, p), hi = std::max(hi, p), ++n;
        }
      REQUIRE(n >= 15);
      r.means.push_back(sum / n);
      if (a < 0.15) r.early = hi - lo;
      else if (a > 0.25) r.late = std::max(r.late, hi - lo);  // the steady scatter, from 0.3 s
    }
    return r;
  };
  const Spread quiet = run(true), plain = run(false);
  std::string means;
  for (double m : quiet.means) means += fmt::format(" {:+.2f}%", 100 * m);
  MESSAGE(fmt::format("quiet start: 0.1-s means from 0.1 s:{}; spread at 0.1-0.2 s {:.1f} % (from 0.3 s {:.1f} %); without it {:.1f} % "
                      "(from 0.3 s {:.1f} %)",
                      means, 100 * quiet.early, 100 * quiet.late, 100 * plain.early, 100 * plain.late));
  for (double m : quiet.means) CHECK(std::abs(m) < 0.02);
  CHECK(quiet.early <= quiet.late);
  CHECK(plain.early > 2.0 * plain.late);
}
