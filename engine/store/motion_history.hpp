// SPDX-License-Identifier: MIT
#pragma once
/// @file A prescribed motion given as a table of points: (t, velocity) or (t, displacement).
///
/// - A **velocity table** is interpolated linearly between its points, so the acceleration is
///   finite and the displacement, its exact integral, is piecewise quadratic.
/// - A **position table** (displacements from where the body was placed) is interpolated by
///   the shape-preserving cubic Hermite of Fritsch & Carlson (SIAM J. Numer. Anal. 17, 1980),
///   per component: C1, so the velocity is continuous, and monotone between points, so a
///   measured history of a rising gate never dips or overshoots between its samples.
/// Outside [t_first, t_last] the body is at rest (velocity zero; before: no displacement,
/// after: the last one). A step moves the body by the exact displacement over [t, t + dt] and
/// gives its particles the mean velocity over the step, so positions and velocities agree.
#include "engine/core/types.hpp"

#include <vector>

namespace engine {

class MotionHistory {
 public:
  enum class Kind { None, Velocity, Position };

  MotionHistory() = default;
  /// Points (t_k, v_k), t strictly increasing (checked by the caller, which names the key).
  static MotionHistory velocity_table(std::vector<double> t, std::vector<Vec3> v);
  /// Points (t_k, x_k) with x_0 = 0.
  static MotionHistory position_table(std::vector<double> t, std::vector<Vec3> x);
  /// Points (t_k, x_k) with their exact velocities dx/dt at t_k (a cubic Hermite between them,
  /// for a motion known in closed form: a wavemaker's stroke), x_0 = 0.
  static MotionHistory position_table(std::vector<double> t, std::vector<Vec3> x, std::vector<Vec3> dxdt);

  /// Repeats the table's last `period` seconds forever after t_last: a periodic motion once
  /// it has started (a wavemaker's stroke after its ramp), so the table does not depend on how
  /// long the run is (a resumed run may go on past the scene's end_time). Position tables only;
  /// the caller makes the displacement at t_last - period equal the one at t_last.
  void repeat_last(double period) { repeat_ = period; }
  double repeat_period() const { return repeat_; }

  Kind kind() const { return kind_; }
  bool empty() const { return kind_ == Kind::None; }
  double t_first() const { return t_.front(); }
  double t_last() const { return t_.back(); }

  /// Velocity at time t [m/s].
  Vec3 velocity(double t) const;
  /// Displacement from the start at time t [m].
  Vec3 displacement(double t) const;
  /// Mean velocity over [t, t + dt] = (x(t + dt) - x(t)) / dt, from the exact integral. Inside one
  /// linear piece of a velocity table it is (v(t) + v(t + dt)) / 2, which for equal end values
  /// is that value to the last bit (a constant table moves a body as a constant velocity does).
  Vec3 mean_velocity(double t, double dt) const;
  /// An upper bound of |v| over [t0, t1] [m/s].
  double max_speed(double t0, double t1) const;
  /// Times at which the displacement can take its extreme values within [0, t_end]: the table's
  /// points, the zeros of a velocity piece, and t_end (a repeating table's later values are its
  /// repeated span's, whose points are among these).
  std::vector<double> extreme_times(double t_end) const;

 private:
  /// Index k of the piece [t_k, t_k+1] that holds t (t inside [t_first, t_last]).
  std::size_t piece(double t) const;
  /// Integral of a linear velocity piece k from t_k to t.
  Vec3 velocity_piece_integral(std::size_t k, double t) const;
  /// t itself, or for a repeating table past t_last its place in the repeated span.
  double folded(double t) const;
  Kind kind_ = Kind::None;
  double repeat_ = 0.0;  ///< seconds repeated after t_last (0: at rest after t_last)
  std::vector<double> t_;
  std::vector<Vec3> value_;   ///< v_k or x_k
  std::vector<Vec3> slope_;   ///< position tables: dx/dt at t_k (Fritsch-Carlson)
  std::vector<Vec3> offset_;  ///< velocity tables: displacement at t_k
};

}  // namespace engine
