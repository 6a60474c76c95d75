// SPDX-License-Identifier: MIT
// Linear wave theory and the wave observers' analyses against closed forms: the dispersion
// relation and its shallow and deep limits, Biesel's transfer functions in both limits, the
// zero-up-crossing height and period of a sampled sinusoid, the harmonic of a signal with a
// drift under it, and the two-gauge separation of an incident and a reflected wave.
#include "systems/observe/wave_record.hpp"
#include "systems/waves/wave_theory.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace systems;

namespace {
constexpr double g = 9.81, pi = std::numbers::pi;
}

TEST_CASE("Waves.the_wavenumber_solves_the_dispersion_relation_and_has_its_limits") {
  for (double h : {0.05, 0.3, 2.0, 50.0})
    for (double period : {0.3, 1.1, 3.0, 12.0}) {
      const double omega = 2.0 * pi / period, k = waves::wavenumber(omega, h, g);
      CHECK(g * k * std::tanh(k * h) == doctest::Approx(omega * omega).epsilon(1e-12));
    }
  // Shallow water (kh = 0.02): c = sqrt(g h) to O((kh)^2) = 4e-4; deep (kh = 30): k = omega^2 / g.
  const double h_shallow = 0.1, omega_shallow = 0.02 / h_shallow * std::sqrt(g * h_shallow);
  CHECK(waves::wavenumber(omega_shallow, h_shallow, g) * h_shallow == doctest::Approx(0.02).epsilon(1e-4));
  const double omega_deep = 2.0 * pi / 0.5;
  CHECK(waves::wavenumber(omega_deep, 30.0 / (omega_deep * omega_deep / g), g) ==
        doctest::Approx(omega_deep * omega_deep / g).epsilon(1e-12));
}

TEST_CASE("Waves.stokes_third_order_dispersion_lengthens_a_steep_wave_and_vanishes_with_its_height") {
  // c = c0 (1 + (ka)^2 D): deep water D -> 1/2 (Stokes 1847), so at kh = 20, ka = 0.1 the
  // wavenumber at fixed omega falls by the factor (1 + 0.005)^2 (omega = k c, c0 = sqrt(g/k)).
  const double omega = 2.0 * pi / 0.7, h_deep = 20.0 / (omega * omega / g);
  const double k_lin = waves::wavenumber(omega, h_deep, g);
  const double k3 = waves::stokes3_wavenumber(omega, h_deep, 2.0 * 0.1 / k_lin, g);
  CHECK(k3 * std::pow(1.0 + 0.5 * std::pow(0.5 * k3 * 2.0 * 0.1 / k_lin, 2), 2) == doctest::Approx(k_lin).epsilon(1e-9));
  CHECK(k3 / k_lin == doctest::Approx(1.0 / (1.005 * 1.005)).epsilon(2e-4));
  CHECK(waves::stokes3_wavenumber(omega, 0.3, 1e-9, g) == doctest::Approx(waves::wavenumber(omega, 0.3, g)).epsilon(1e-12));
}

TEST_CASE("Waves.biesels_transfer_functions_tend_to_their_shallow_and_deep_limits") {
  // Shallow water: a piston's stroke moves the whole column, H/S = kh; a flap's moves it half on
  // average, kh / 2 (Dean & Dalrymple §6.2). Deep water: both tend to 2.
  CHECK(waves::piston_height_per_stroke(1e-3) == doctest::Approx(1e-3).epsilon(1e-5));
  CHECK(waves::flap_height_per_stroke(1e-3) == doctest::Approx(0.5e-3).epsilon(1e-5));
  CHECK(waves::piston_height_per_stroke(20.0) == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(waves::flap_height_per_stroke(200.0) == doctest::Approx(2.0 * (1.0 - 1.0 / 200.0)).epsilon(1e-9));
  CHECK(waves::breaking_steepness(1e3) == doctest::Approx(0.142));
}

TEST_CASE("Waves.zero_up_crossing_reads_the_height_and_period_of_a_sampled_sinusoid") {
  // eta = 0.3 + 0.02 sin(omega t + 0.4), T = 1.1 s, sampled every 0.01 s over 7 s: the height is
  // 0.04 within the sampling's flattening of a crest, 1 - cos(omega dt / 2) ~ 4e-4, and the period
  // within the linear interpolation's error at the crossings (far below 1e-3 T).
  const double period = 1.1, omega = 2.0 * pi / period;
  observe::WaveRecord r;
  for (int k = 0; k <= 700; ++k) r.add(0.01 * k, 0.3 + 0.02 * std::sin(omega * 0.01 * k + 0.4));
  const auto u = observe::zero_up_crossing(r);
  CHECK(u.waves >= 5);
  CHECK(u.height == doctest::Approx(0.04).epsilon(1e-3));
  CHECK(u.period == doctest::Approx(period).epsilon(1e-4));
  // A wave that never completes has no statistics.
  observe::WaveRecord short_record;
  for (int k = 0; k <= 50; ++k) short_record.add(0.01 * k, std::sin(omega * 0.01 * k));
  CHECK(observe::zero_up_crossing(short_record).waves == 0);
}

TEST_CASE("Waves.the_dead_band_keeps_a_gauge_step_back_across_the_mean_from_counting_as_a_wave") {
  // The same sinusoid read by a gauge that moves in steps: on each down flank, just after the
  // mean, the level steps back 3 mm above it for one sample (what the top-particle gauge does at
  // l0 = 1 cm). Without a dead band each step back is an up-crossing (twice the waves, about
  // half the period); with the default l0 / 2 = 5 mm the analysis reads the sinusoid's period
  // and height again.
  const double period = 1.1, omega = 2.0 * pi / period, mean = 0.3;
  observe::WaveRecord r;
  bool stepped = false;
  for (int k = 0; k <= 700; ++k) {
    const double t = 0.01 * k, phase = std::fmod(omega * t + 0.4, 2.0 * pi);
    double v = mean + 0.02 * std::sin(omega * t + 0.4);
    const bool just_past_mean_going_down = phase > pi + 0.1 && phase < pi + 0.3;
    if (just_past_mean_going_down && !stepped) v = mean + 0.003, stepped = true;
    if (!just_past_mean_going_down) stepped = false;
    r.add(t, v);
  }
  const auto jittery = observe::zero_up_crossing(r);
  CHECK(jittery.period < 0.75 * period);
  const auto banded = observe::zero_up_crossing(r, 0.005);
  CHECK(banded.waves >= 5);
  CHECK(banded.period == doctest::Approx(period).epsilon(1e-3));
  CHECK(banded.height == doctest::Approx(0.04).epsilon(2e-3));
}

TEST_CASE("Waves.the_harmonic_reads_amplitude_and_phase_and_detrending_removes_a_drift") {
  const double period = 0.8, omega = 2.0 * pi / period, a = 0.015, phase = 1.1;
  observe::WaveRecord r;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 2.0 + 0.005 * k;
    r.add(t, 0.7 + 0.03 * t + a * std::cos(omega * t + phase));  // a drift of 3 cm/s under it
  }
  const auto z = observe::harmonic(r, omega, true);
  CHECK(std::abs(z) == doctest::Approx(a).epsilon(2e-3));
  CHECK(std::arg(z) == doctest::Approx(phase).epsilon(2e-3));
  CHECK(observe::trend_slope(r, omega) == doctest::Approx(0.03).epsilon(1e-3));
  // Without removing the drift the ramp leaks into the harmonic: the test of the detrending.
  CHECK(std::abs(std::abs(observe::harmonic(r, omega, false)) - a) > 0.1 * a);
}

TEST_CASE("Waves.two_gauges_separate_an_incident_and_a_reflected_wave") {
  // eta(x, t) = a_I cos(omega t - k x) + a_R cos(omega t + k x + phi): gauges 0.3 lambda apart.
  const double h = 0.3, period = 1.1, omega = 2.0 * pi / period, k = waves::wavenumber(omega, h, g);
  const double a_i = 0.025, a_r = 0.004, x1 = 3.6, x2 = x1 + 0.3 * 2.0 * pi / k;
  observe::WaveRecord g1, g2;
  for (int n = 0; n <= 800; ++n) {
    const double t = 9.0 + 0.01 * n;
    const auto eta = [&](double x) { return 0.3 + a_i * std::cos(omega * t - k * x) + a_r * std::cos(omega * t + k * x + 0.7); };
    g1.add(t, eta(x1)), g2.add(t, eta(x2));
  }
  const auto ir = observe::separate_incident_reflected(observe::harmonic(g1, omega), observe::harmonic(g2, omega), k, x1, x2);
  CHECK(ir.incident == doctest::Approx(a_i).epsilon(2e-3));
  CHECK(ir.reflected == doctest::Approx(a_r).epsilon(1e-2));
  // Swapping the gauges must not change the answer (the method has no preferred gauge).
  const auto swapped = observe::separate_incident_reflected(observe::harmonic(g2, omega), observe::harmonic(g1, omega), k, x2, x1);
  CHECK(swapped.reflected == doctest::Approx(ir.reflected).epsilon(1e-9));
}
