// SPDX-License-Identifier: MIT
#include "systems/waves/wave_theory.hpp"

#include <cmath>

namespace systems::waves {

double wavenumber(double omega, double depth, double g) {
  // Eckart (1952): k = (omega^2 / g) / sqrt(tanh(omega^2 h / g)), within 5 % for every depth;
  // then Newton on f(k) = g k tanh(kh) - omega^2, which is increasing and concave in k.
  const double k_deep = omega * omega / g;
  double k = k_deep / std::sqrt(std::tanh(k_deep * depth));
  for (int it = 0; it < 50; ++it) {
    const double t = std::tanh(k * depth);
    const double f = g * k * t - omega * omega;
    const double df = g * t + g * k * depth * (1.0 - t * t);
    const double step = f / df;
    k -= step;
    if (std::abs(step) < 1e-15 * k) break;
  }
  return k;
}

double stokes3_wavenumber(double omega, double depth, double height, double g) {
  const auto residual = [&](double k) {
    const double t = std::tanh(k * depth), t2 = t * t, ka = 0.5 * k * height;
    const double d = (9.0 - 10.0 * t2 + 9.0 * t2 * t2) / (16.0 * t2 * t2);
    return k * std::sqrt(g * t / k) * (1.0 + ka * ka * d) - omega;
  };
  // The secant method from the linear wavenumber and a point 1 % below it (the correction is a
  // few per cent for the waves floe makes: residual(k) is smooth and increasing there).
  double k0 = wavenumber(omega, depth, g), k1 = 0.99 * k0;
  double f0 = residual(k0), f1 = residual(k1);
  for (int it = 0; it < 60 && f1 != f0; ++it) {
    const double k2 = k1 - f1 * (k1 - k0) / (f1 - f0);
    k0 = k1, f0 = f1, k1 = k2, f1 = residual(k1);
    if (std::abs(k1 - k0) < 1e-14 * k1) break;
  }
  return k1;
}

double piston_height_per_stroke(double kh) {
  return 2.0 * (std::cosh(2.0 * kh) - 1.0) / (std::sinh(2.0 * kh) + 2.0 * kh);
}

double flap_height_per_stroke(double kh) {
  return 4.0 * (std::sinh(kh) / kh) * (kh * std::sinh(kh) - std::cosh(kh) + 1.0) / (std::sinh(2.0 * kh) + 2.0 * kh);
}

double breaking_steepness(double kh) { return 0.142 * std::tanh(kh); }

double surface_stokes_drift(double height, double omega, double k, double depth) {
  const double a = 0.5 * height, s = std::sinh(k * depth);
  return omega * k * a * a * std::cosh(2.0 * k * depth) / (2.0 * s * s);
}

double surface_orbit_surge(double height, double kh) { return 0.5 * height / std::tanh(kh); }

}  // namespace systems::waves
