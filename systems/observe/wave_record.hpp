// SPDX-License-Identifier: MIT
#pragma once
/// @file A signal sampled at the output times over a window, and the analyses of a wave record
/// the wave observers share: the zero-up-crossing statistics (IAHR 1989 list of sea-state
/// parameters) and the complex amplitude at one frequency (a discrete Fourier coefficient over
/// whole periods).
#include "engine/registry/registry.hpp"
#include "engine/scene/scene.hpp"
#include "engine/store/state.hpp"
#include "systems/scene/wavemaker.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

namespace systems::observe {

/// The observation window [t_start, t_end] of a wave observer (keys t_start, t_end; default: the
/// whole run). Its samples are the output times inside it.
struct ObservationWindow {
  double start = 0.0, end = 0.0;
  static ObservationWindow read(engine::SystemArgs& a) {
    ObservationWindow w;
    w.start = a.params.get_real("t_start", 0.0, engine::Bounds::non_negative(), "start of the window [s] (after the ramp)");
    w.end = a.params.get_real("t_end", a.description.end_time, engine::Bounds::positive(), "end of the window [s]");
    if (!(w.end > w.start)) a.params.fail("t_end", fmt::format("must come after t_start = {} s", w.start));
    return w;
  }
  bool contains(double t) const { return t >= start * (1.0 - 1e-12) && t <= end * (1.0 + 1e-12); }
};

/// The wave an observer analyses: `period` and `depth` given, or those of the scene's one
/// [[wavemaker]]; also its wavenumber from the dispersion relation.
struct TargetWave {
  double period = 0.0, depth = 0.0, k = 0.0;
  double omega() const { return 2.0 * std::numbers::pi / period; }
  static TargetWave read(engine::SystemArgs& a, bool need_depth);
};

/// Samples (t, value) in time order, kept for checkpoints.
struct WaveRecord {
  std::vector<double> t, value;
  void add(double time, double v) { t.push_back(time), value.push_back(v); }
  void save(engine::StateSection& out, const std::string& key) const {
    out.put_vector(key + "_t", t), out.put_vector(key + "_v", value);
  }
  void load(const engine::StateSection& in, const std::string& key) {
    in.get_vector(key + "_t", t), in.get_vector(key + "_v", value);
  }
};

/// Zero-up-crossing statistics about the record's mean: the mean height (crest minus trough of
/// each wave between two up-crossings) and mean period of the complete waves. waves = 0 until a
/// wave is complete (then height and period are 0).
struct UpCrossing {
  double height = 0.0, period = 0.0, mean = 0.0;
  int waves = 0;
};

/// The zero-up-crossing analysis of a record, with a dead band: an up-crossing of the mean
/// counts only once the level has been more than `dead_band` below the mean since the last one
/// (a Schmitt trigger). A gauge's jitter about the mean smaller than its resolution is then not
/// a wave: the top-particle gauge moves in steps of up to l0, and on a wave's flank a step back
/// across the mean would otherwise count as a short extra wave (halving one wave's period).
inline UpCrossing zero_up_crossing(const WaveRecord& r, double dead_band = 0.0) {
  UpCrossing out;
  const std::size_t n = r.value.size();
  if (n < 3) return out;
  for (double v : r.value) out.mean += v;
  out.mean /= static_cast<double>(n);
  // Up-crossing times, linear between the samples; the crest and trough between two of them.
  double last_crossing = -1.0, hi = -1e300, lo = 1e300, height_sum = 0.0, first = 0.0;
  bool armed = false;  // set by the first sample below the band (a is sample k - 1)
  for (std::size_t k = 1; k < n; ++k) {
    const double a = r.value[k - 1] - out.mean, b = r.value[k] - out.mean;
    armed = armed || a < -dead_band;
    if (armed && a < 0.0 && b >= 0.0) {
      const double tc = r.t[k - 1] + (r.t[k] - r.t[k - 1]) * (-a / (b - a));
      if (last_crossing >= 0.0) height_sum += hi - lo, ++out.waves;
      else first = tc;
      last_crossing = tc, hi = -1e300, lo = 1e300, armed = false;
    }
    hi = std::max(hi, r.value[k]), lo = std::min(lo, r.value[k]);
  }
  if (out.waves > 0) out.height = height_sum / out.waves, out.period = (last_crossing - first) / out.waves;
  return out;
}

/// The first sample of the last whole number of periods 2 pi / omega in the record (the record's
/// size when it spans less than one period).
inline std::size_t whole_periods_start(const WaveRecord& r, double omega) {
  const std::size_t n = r.t.size();
  if (n < 2) return n;
  const double period = 2.0 * std::numbers::pi / omega, span = r.t.back() - r.t.front();
  const double whole = std::floor(span / period * (1.0 + 1e-12)) * period;
  if (whole <= 0.0) return n;
  const double t0 = r.t.back() - whole;
  std::size_t k0 = 0;
  while (k0 + 1 < n && r.t[k0] < t0 - 1e-9 * period) ++k0;
  return k0;
}

/// Least-squares fit of s(t) ~ c0 + c1 (t - t_mid) + a cos(omega t) + b sin(omega t) over the
/// samples from k0 on: a line (a floe's drift) and the wave's frequency fitted together, so the
/// line does not absorb part of the oscillation (a line fitted alone over whole periods does: its
/// slope picks up ~a / (N pi) per period from a sinusoid's correlation with t).
struct DriftAndHarmonic {
  double slope = 0.0;
  std::complex<double> z;  ///< a - i b: the oscillation is Re(z e^{i omega t})
};
inline DriftAndHarmonic fit_drift_and_harmonic(const WaveRecord& r, std::size_t k0, double omega) {
  const std::size_t n = r.t.size();
  DriftAndHarmonic out;
  if (k0 + 4 > n) return out;
  const double t_mid = 0.5 * (r.t[k0] + r.t.back());
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (std::size_t k = k0; k < n; ++k) {
    const Eigen::Vector4d basis(1.0, r.t[k] - t_mid, std::cos(omega * r.t[k]), std::sin(omega * r.t[k]));
    normal += basis * basis.transpose();
    rhs += basis * r.value[k];
  }
  const Eigen::Vector4d c = normal.ldlt().solve(rhs);
  out.slope = c[1];
  out.z = {c[2], -c[3]};
  return out;
}

/// Mean drift over the last whole periods [unit/s]: the line's slope of fit_drift_and_harmonic.
inline double trend_slope(const WaveRecord& r, double omega) {
  return fit_drift_and_harmonic(r, whole_periods_start(r, omega), omega).slope;
}

/// Complex amplitude Z of the component at angular frequency omega, signal ~ Re(Z e^{i omega t}),
/// over the last whole number of periods in the record (none: 0): the Fourier coefficient
/// Z = (2 / T_w) integral of s(t) e^{-i omega t} dt by the trapezoid rule, or with `detrend` the
/// joint fit with a line (fit_drift_and_harmonic: a floe's drift under its surge).
inline std::complex<double> harmonic(const WaveRecord& r, double omega, bool detrend = false) {
  const std::size_t n = r.t.size(), k0 = whole_periods_start(r, omega);
  if (k0 + 1 >= n) return {};
  if (detrend) return fit_drift_and_harmonic(r, k0, omega).z;
  const auto f = [&](std::size_t j) { return r.value[j] * std::exp(std::complex<double>(0.0, -omega * r.t[j])); };
  std::complex<double> z{};
  for (std::size_t k = k0 + 1; k < n; ++k) z += 0.5 * (r.t[k] - r.t[k - 1]) * (f(k - 1) + f(k));
  return z * (2.0 / (r.t.back() - r.t[k0]));
}

/// Incident and reflected amplitudes from two gauges dx apart on a wave of wavenumber k
/// (Goda & Suzuki 1976): with eta_j = Re[(a_I e^{-i k x_j} + a_R e^{i k x_j}) e^{i omega t}] and Z_j
/// each gauge's harmonic, the 2x2 system gives a_I and a_R, singular where sin(k dx) = 0.
struct IncidentReflected {
  double incident = 0.0, reflected = 0.0;
};
inline IncidentReflected separate_incident_reflected(std::complex<double> z1, std::complex<double> z2, double k, double x1,
                                                     double x2) {
  using C = std::complex<double>;
  const C e1m = std::exp(C(0.0, -k * x1)), e1p = std::exp(C(0.0, k * x1));
  const C e2m = std::exp(C(0.0, -k * x2)), e2p = std::exp(C(0.0, k * x2));
  const C det = e1m * e2p - e1p * e2m;
  return {std::abs((z1 * e2p - z2 * e1p) / det), std::abs((z2 * e1m - z1 * e2m) / det)};
}

}  // namespace systems::observe

#include "systems/waves/wave_theory.hpp"

namespace systems::observe {

inline TargetWave TargetWave::read(engine::SystemArgs& a, bool need_depth) {
  const auto& makers = scene::wavemakers(a.description);
  const scene::Wavemaker* only = makers.size() == 1 ? &makers.front() : nullptr;
  TargetWave w;
  const auto given = [&](const char* key, const char* doc, double maker_value) {
    if (const auto v = a.params.optional_real(key, engine::Bounds::positive(), doc)) return *v;
    if (!only)
      a.params.fail(key, fmt::format("give the wave's {}: the scene has {} [[wavemaker]] tables to take it from", key,
                                     makers.size()));
    if (!(maker_value > 0.0))
      a.params.fail(key, fmt::format("give the wave's {}: wavemaker '{}' is driven by a stroke_history, which has no one {}",
                                     key, only->label, key));
    return maker_value;
  };
  w.period = given("period", "wave period [s] (default: the scene's wavemaker's)", only ? only->period : 0.0);
  if (need_depth) {
    w.depth = given("depth", "still water depth [m] (default: at the scene's wavemaker)", only ? only->depth : 0.0);
    w.k = waves::wavenumber(w.omega(), w.depth, -a.scene.gravity.z());
  }
  return w;
}

}  // namespace systems::observe
