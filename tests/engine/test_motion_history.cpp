// SPDX-License-Identifier: MIT
// A prescribed motion from a table (engine/store/motion_history.hpp) against closed forms: a
// constant velocity table moves a body exactly as the constant velocity does, a linear velocity
// ramp integrates to its parabola, a step-by-step walk with the mean velocities lands on the
// exact displacement, and the monotone cubic through positions is C1, monotone, exact for a
// straight line and converges on a smooth history at the cubic Hermite's rate.
#include "engine/store/motion_history.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using engine::MotionHistory;
using engine::Vec3;

TEST_CASE("MotionHistory.a_constant_velocity_table_moves_as_the_constant_velocity_to_the_last_bit") {
  const Vec3 v(0.0, 0.0, 0.4);
  const auto m = MotionHistory::velocity_table({0.0, 0.75}, {v, v});
  const double dt = 1.646090535e-4;
  // Inside the table, each step's mean velocity is v bit for bit (the scene test then compares
  // whole runs byte for byte).
  for (int n = 0; n * dt + dt <= 0.75; n += 97) {
    const Vec3 u = m.mean_velocity(n * dt, dt);
    CHECK(u.x() == 0.0);
    CHECK(u.y() == 0.0);
    CHECK(u.z() == v.z());
  }
  CHECK(m.displacement(0.5).z() == doctest::Approx(0.2).epsilon(1e-15));
  // The step across the table's end moves the body only up to t = 0.75, then it is at rest.
  const double t = 0.75 - 0.25 * dt;
  CHECK(m.mean_velocity(t, dt).z() == doctest::Approx(0.4 * 0.25).epsilon(1e-9));
  CHECK(m.mean_velocity(0.8, dt).norm() == 0.0);
  CHECK(m.velocity(0.8).norm() == 0.0);
  CHECK(m.displacement(2.0).z() == doctest::Approx(0.3).epsilon(1e-15));
}

TEST_CASE("MotionHistory.a_linear_velocity_ramp_integrates_to_its_parabola") {
  // v = a t up to 0.1 s, then constant, then back to rest at 0.3 s.
  const double a = 4.0;
  const auto m = MotionHistory::velocity_table({0.0, 0.1, 0.2, 0.3}, {Vec3::Zero(), Vec3(0, 0, 0.4), Vec3(0, 0, 0.4), Vec3::Zero()});
  CHECK(m.displacement(0.05).z() == doctest::Approx(0.5 * a * 0.05 * 0.05).epsilon(1e-14));
  CHECK(m.displacement(0.15).z() == doctest::Approx(0.02 + 0.4 * 0.05).epsilon(1e-14));
  CHECK(m.displacement(0.3).z() == doctest::Approx(0.02 + 0.04 + 0.02).epsilon(1e-14));
  CHECK(m.velocity(0.05).z() == doctest::Approx(0.2).epsilon(1e-14));
  // Walking the table with steps that straddle its points lands on the exact displacement.
  const double dt = 0.0007;
  double z = 0.0, t = 0.0;
  for (; t + dt <= 0.35; t += dt) z += dt * m.mean_velocity(t, dt).z();
  CHECK(z == doctest::Approx(m.displacement(t).z()).epsilon(1e-12));
  // The speed bound covers the ramp's top, which lies between the two ends asked about.
  CHECK(m.max_speed(0.05, 0.25) == doctest::Approx(0.4));
  CHECK(m.max_speed(0.0, 0.05) == doctest::Approx(0.2));
}

TEST_CASE("MotionHistory.the_position_cubic_is_exact_for_a_line_c1_and_monotone") {
  // A straight line: every Fritsch-Carlson slope is its speed, so the cubic is the line.
  const auto line = MotionHistory::position_table({0.0, 0.1, 0.25, 0.4}, {Vec3::Zero(), Vec3(0, 0, 0.04), Vec3(0, 0, 0.1), Vec3(0, 0, 0.16)});
  for (double t = 0.0; t <= 0.4; t += 0.013) {
    CHECK(line.displacement(t).z() == doctest::Approx(0.4 * t).epsilon(1e-13));
    CHECK(line.velocity(t).z() == doctest::Approx(0.4).epsilon(1e-12));
  }
  // A gate that waits, rises fast, then slowly: the cubic passes through the points, never
  // goes down (monotone data), and its velocity has no jump at the points (C1).
  const std::vector<double> t{0.0, 0.05, 0.1, 0.12, 0.3, 0.5};
  const std::vector<double> z{0.0, 0.0, 0.01, 0.05, 0.08, 0.09};
  std::vector<Vec3> x;
  for (double zk : z) x.emplace_back(0.0, 0.0, zk);
  const auto m = MotionHistory::position_table(t, x);
  for (std::size_t k = 0; k < t.size(); ++k) CHECK(m.displacement(t[k]).z() == doctest::Approx(z[k]).epsilon(1e-14));
  double last = 0.0;
  for (double s = 0.0; s <= 0.5; s += 1e-4) {
    const double zs = m.displacement(s).z();
    CHECK(zs >= last - 1e-15);
    CHECK(m.velocity(s).z() >= -1e-12);
    last = zs;
  }
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const double eps = 1e-9;
    CHECK(m.velocity(t[k] - eps).z() == doctest::Approx(m.velocity(t[k] + eps).z()).epsilon(1e-5));
  }
  // The flat start stays flat (no creeping before the gate is pulled).
  CHECK(m.displacement(0.03).z() == 0.0);
  // The bound holds against the sampled speeds.
  double fastest = 0.0;
  for (double s = 0.09; s <= 0.2; s += 1e-5) fastest = std::max(fastest, std::abs(m.velocity(s).z()));
  CHECK(m.max_speed(0.09, 0.2) >= fastest * (1 - 1e-12));
}

TEST_CASE("MotionHistory.the_position_cubic_converges_on_a_smooth_history") {
  // z(t) = A (1 - cos(pi t / T)) / 2, a gate starting and ending at rest, sampled at n + 1
  // points. Shape-preserving cubics converge at least at second order (Fritsch & Carlson
  // 1980); halving h must cut the largest error at least by 3.5 (4 = second order, with room
  // for the ends' one-sided slopes), and 10 intervals must already be within 1 % of A.
  const double A = 0.3, T = 0.75;
  auto max_error = [&](int n) {
    std::vector<double> t;
    std::vector<Vec3> x;
    for (int k = 0; k <= n; ++k) {
      t.push_back(T * k / n);
      x.emplace_back(0.0, 0.0, 0.5 * A * (1 - std::cos(std::numbers::pi * k / n)));
    }
    const auto m = MotionHistory::position_table(t, x);
    double e = 0.0;
    for (double s = 0.0; s <= T; s += T / 2000)
      e = std::max(e, std::abs(m.displacement(s).z() - 0.5 * A * (1 - std::cos(std::numbers::pi * s / T))));
    return e;
  };
  const double e10 = max_error(10), e20 = max_error(20), e40 = max_error(40);
  MESSAGE("max error " << e10 << " / " << e20 << " / " << e40 << " m at 10 / 20 / 40 intervals");
  CHECK(e10 < 0.01 * A);
  CHECK(e10 / e20 > 3.5);
  CHECK(e20 / e40 > 3.5);
}

TEST_CASE("MotionHistory.extreme_times_hold_a_velocity_sign_change") {
  // Up at 0.4 m/s, then down: the highest point is where the velocity crosses zero (t = 0.15).
  const auto m = MotionHistory::velocity_table({0.0, 0.1, 0.2}, {Vec3(0, 0, 0.4), Vec3(0, 0, 0.2), Vec3(0, 0, -0.2)});
  double highest = 0.0;
  for (double te : m.extreme_times(1.0)) highest = std::max(highest, m.displacement(te).z());
  CHECK(highest == doctest::Approx(0.03 + 0.5 * 0.05 * 0.2).epsilon(1e-14));
}

TEST_CASE("MotionHistory.a_position_table_with_exact_velocities_follows_a_sinusoid") {
  // A wavemaker's stroke: x = A sin(omega t) tabulated 128 points a period with its exact dx/dt.
  // The cubic Hermite's error is at most h^4 / 384 max|x''''| = A (omega h)^4 / 384 = 1.5e-8 A here
  // (reached near the crests), and its velocity's is O(h^3), ~1e-6 A omega.
  const double amplitude = 0.02, period = 1.1, omega = 2.0 * std::numbers::pi / period, h = period / 128.0;
  std::vector<double> t;
  std::vector<Vec3> x, v;
  for (int k = 0; k <= 600; ++k) {
    t.push_back(k * h);
    x.emplace_back(amplitude * std::sin(omega * k * h), 0.0, 0.0);
    v.emplace_back(amplitude * omega * std::cos(omega * k * h), 0.0, 0.0);
  }
  const auto m = MotionHistory::position_table(t, x, v);
  double worst_x = 0.0, worst_v = 0.0;
  for (double s = 0.0; s < 500.0 * h; s += 0.37 * h) {
    worst_x = std::max(worst_x, std::abs(m.displacement(s).x() - amplitude * std::sin(omega * s)));
    worst_v = std::max(worst_v, std::abs(m.velocity(s).x() - amplitude * omega * std::cos(omega * s)));
  }
  const double bound = amplitude * std::pow(omega * h, 4) / 384.0;
  CHECK(worst_x <= bound * (1.0 + 1e-6));
  CHECK(worst_x > 0.5 * bound);  // the cubic's own error, not something larger or an exact copy
  CHECK(worst_v < 1e-5 * amplitude * omega);
  CHECK(m.max_speed(0.0, 500.0 * h) == doctest::Approx(amplitude * omega).epsilon(1e-6));
}

TEST_CASE("MotionHistory.a_repeating_table_goes_on_as_its_last_span_forever") {
  // One period of x = A sin(omega t) after a rest at zero; repeated, it is the sinusoid at any
  // later time (to the Hermite table's error), its velocity too, and the bound on its speed
  // over a later interval is the period's.
  const double amplitude = 0.02, period = 1.1, omega = 2.0 * std::numbers::pi / period, h = period / 128.0;
  std::vector<double> t;
  std::vector<Vec3> x, v;
  for (int k = 0; k <= 128; ++k) {
    t.push_back(k * h);
    x.emplace_back(amplitude * std::sin(omega * k * h), 0.0, 0.0);
    v.emplace_back(amplitude * omega * std::cos(omega * k * h), 0.0, 0.0);
  }
  x.back() = x.front(), v.back() = v.front();
  auto m = MotionHistory::position_table(t, x, v);
  CHECK(m.displacement(50.0 * period + 0.3).x() == 0.0);  // at rest after t_last, not repeating
  m.repeat_last(period);
  const double bound = amplitude * std::pow(omega * h, 4) / 384.0;
  for (double s : {1.3, 7.77, 123.456, 1e4 + 0.1}) {
    CAPTURE(s);
    CHECK(std::abs(m.displacement(s).x() - amplitude * std::sin(omega * s)) < bound * (1.0 + 1e-6) + 1e-12 * s * amplitude * omega);
    CHECK(std::abs(m.velocity(s).x() - amplitude * omega * std::cos(omega * s)) < 1e-5 * amplitude * omega);
    CHECK(m.mean_velocity(s, 1e-3).x() ==
          doctest::Approx((m.displacement(s + 1e-3).x() - m.displacement(s).x()) / 1e-3).epsilon(1e-9));
  }
  CHECK(m.max_speed(500.0, 501.0) == doctest::Approx(amplitude * omega).epsilon(1e-6));
}
