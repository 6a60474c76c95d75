// SPDX-License-Identifier: MIT
#include "engine/store/motion_history.hpp"

#include <algorithm>
#include <cmath>

namespace engine {

namespace {

/// Fritsch-Carlson slopes of one component: the weighted harmonic mean of the neighbouring
/// secants where they agree in sign (zero where they do not, so a flat stretch stays flat), the
/// three-point one-sided formula at the ends, limited to keep the ends monotone.
std::vector<double> monotone_slopes(const std::vector<double>& t, const std::vector<double>& x) {
  const std::size_t n = t.size();
  std::vector<double> h(n - 1), secant(n - 1), d(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) h[k] = t[k + 1] - t[k], secant[k] = (x[k + 1] - x[k]) / h[k];
  if (n == 2) return {secant[0], secant[0]};
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (secant[k - 1] * secant[k] <= 0.0) continue;
    const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
    d[k] = (w1 + w2) / (w1 / secant[k - 1] + w2 / secant[k]);
  }
  auto end_slope = [](double h0, double h1, double s0, double s1) {
    double e = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if (e * s0 <= 0.0) return 0.0;
    if (s0 * s1 < 0.0 && std::abs(e) > 3.0 * std::abs(s0)) e = 3.0 * s0;
    return e;
  };
  d[0] = end_slope(h[0], h[1], secant[0], secant[1]);
  d[n - 1] = end_slope(h[n - 2], h[n - 3], secant[n - 2], secant[n - 3]);
  return d;
}

}  // namespace

MotionHistory MotionHistory::velocity_table(std::vector<double> t, std::vector<Vec3> v) {
  MotionHistory m;
  m.kind_ = Kind::Velocity;
  m.t_ = std::move(t), m.value_ = std::move(v);
  m.offset_.assign(m.t_.size(), Vec3::Zero());
  for (std::size_t k = 0; k + 1 < m.t_.size(); ++k)
    m.offset_[k + 1] = m.offset_[k] + 0.5 * (m.t_[k + 1] - m.t_[k]) * (m.value_[k] + m.value_[k + 1]);
  return m;
}

MotionHistory MotionHistory::position_table(std::vector<double> t, std::vector<Vec3> x) {
  MotionHistory m;
  m.kind_ = Kind::Position;
  m.t_ = std::move(t), m.value_ = std::move(x);
  m.slope_.assign(m.t_.size(), Vec3::Zero());
  std::vector<double> component(m.t_.size());
  for (int a = 0; a < 3; ++a) {
    for (std::size_t k = 0; k < m.t_.size(); ++k) component[k] = m.value_[k][a];
    const auto d = monotone_slopes(m.t_, component);
    for (std::size_t k = 0; k < m.t_.size(); ++k) m.slope_[k][a] = d[k];
  }
  return m;
}

MotionHistory MotionHistory::position_table(std::vector<double> t, std::vector<Vec3> x, std::vector<Vec3> dxdt) {
  MotionHistory m;
  m.kind_ = Kind::Position;
  m.t_ = std::move(t), m.value_ = std::move(x), m.slope_ = std::move(dxdt);
  return m;
}

std::size_t MotionHistory::piece(double t) const {
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const auto k = as_size(std::max<std::ptrdiff_t>(it - t_.begin() - 1, 0));
  return std::min(k, t_.size() - 2);
}

Vec3 MotionHistory::velocity_piece_integral(std::size_t k, double t) const {
  const double h = t_[k + 1] - t_[k];
  const Vec3 vt = value_[k] + (value_[k + 1] - value_[k]) * ((t - t_[k]) / h);
  return 0.5 * (t - t_[k]) * (value_[k] + vt);
}

double MotionHistory::folded(double t) const {
  if (repeat_ <= 0.0 || !(t > t_.back())) return t;
  const double span_start = t_.back() - repeat_;
  return span_start + std::fmod(t - span_start, repeat_);
}

Vec3 MotionHistory::velocity(double t) const {
  t = folded(t);
  if (empty() || t < t_.front() || t > t_.back()) return Vec3::Zero();
  const std::size_t k = piece(t);
  const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
  if (kind_ == Kind::Velocity) return value_[k] + (value_[k + 1] - value_[k]) * s;
  const Vec3 dx = value_[k] - value_[k + 1];
  return ((6.0 * s * s - 6.0 * s) * dx) / h + (3.0 * s * s - 4.0 * s + 1.0) * slope_[k] +
         (3.0 * s * s - 2.0 * s) * slope_[k + 1];
}

Vec3 MotionHistory::displacement(double t) const {
  t = folded(t);
  if (empty() || t <= t_.front()) return Vec3::Zero();
  if (t >= t_.back()) return kind_ == Kind::Velocity ? offset_.back() : value_.back();
  const std::size_t k = piece(t);
  if (kind_ == Kind::Velocity) return offset_[k] + velocity_piece_integral(k, t);
  const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h, s2 = s * s, s3 = s2 * s;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * value_[k] + (s3 - 2.0 * s2 + s) * h * slope_[k] +
         (-2.0 * s3 + 3.0 * s2) * value_[k + 1] + (s3 - s2) * h * slope_[k + 1];
}

Vec3 MotionHistory::mean_velocity(double t, double dt) const {
  if (empty() || t + dt <= t_.front() || (t >= t_.back() && repeat_ <= 0.0)) return Vec3::Zero();
  if (kind_ == Kind::Velocity && t >= t_.front()) {
    const std::size_t k = piece(t);
    // Inside one linear piece the trapezoid is exact, and bit for bit the constant when the
    // piece is constant ((v + v) / 2 = v).
    if (t + dt <= t_[k + 1]) return 0.5 * (velocity(t) + velocity(t + dt));
  }
  return (displacement(t + dt) - displacement(t)) / dt;
}

double MotionHistory::max_speed(double t0, double t1) const {
  if (repeat_ > 0.0 && t1 > t_.back()) {
    // Past t_last the motion is the repeated span's: bound it there and before t_last.
    const double before = t0 < t_.back() ? max_speed(t0, t_.back()) : 0.0;
    return std::max(before, max_speed(t_.back() - repeat_, t_.back()));
  }
  if (empty() || t1 < t_.front() || t0 > t_.back()) return 0.0;
  const double a = std::max(t0, t_.front()), b = std::min(t1, t_.back());
  // Per component the largest |v_c| at the candidate times: the ends, the points between and,
  // for the cubic of a position table, the vertex of each piece's quadratic velocity.
  Vec3 bound = velocity(a).cwiseAbs().cwiseMax(velocity(b).cwiseAbs());
  for (std::size_t k = piece(a); k + 1 < t_.size() && t_[k] <= b; ++k) {
    if (t_[k] >= a) bound = bound.cwiseMax(velocity(t_[k]).cwiseAbs());
    if (kind_ != Kind::Position) continue;
    const double h = t_[k + 1] - t_[k];
    for (int c = 0; c < 3; ++c) {
      const double dx = value_[k][c] - value_[k + 1][c];
      const double qa = 6.0 * dx + 3.0 * h * (slope_[k][c] + slope_[k + 1][c]);
      const double qb = -6.0 * dx - 4.0 * h * slope_[k][c] - 2.0 * h * slope_[k + 1][c];
      if (qa == 0.0) continue;
      const double tv = t_[k] - qb / (2.0 * qa) * h;
      if (tv > a && tv < b) bound[c] = std::max(bound[c], std::abs(velocity(tv)[c]));
    }
  }
  return bound.norm();
}

std::vector<double> MotionHistory::extreme_times(double t_end) const {
  std::vector<double> out{t_end};
  if (empty()) return out;
  for (std::size_t k = 0; k < t_.size(); ++k) {
    if (t_[k] <= t_end) out.push_back(t_[k]);
    if (kind_ != Kind::Velocity || k + 1 == t_.size()) continue;
    for (int c = 0; c < 3; ++c) {
      const double v0 = value_[k][c], v1 = value_[k + 1][c];
      if (v0 * v1 >= 0.0) continue;
      const double tz = t_[k] + (t_[k + 1] - t_[k]) * v0 / (v0 - v1);
      if (tz <= t_end) out.push_back(tz);
    }
  }
  // A repeating table takes after t_last only the values of its repeated span, whose points
  // are among the table's: no time after t_last adds an extreme.
  return out;
}

}  // namespace engine
