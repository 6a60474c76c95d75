// SPDX-License-Identifier: MIT
#pragma once
/// @file The damped-Hertz references the flat-contact tests compare with (see
/// tests/systems/test_dem_contact.cpp for where they come from).
#include <cmath>

namespace floe_test::hertz {

/// Effective moduli E_kl of the paper's materials (Table 3) [Pa].
inline const double kPpOnPlexiglass = 1.0 / ((1 - 0.37 * 0.37) / 1.0e9 + (1 - 0.40 * 0.40) / 3.3e9);
inline const double kPpOnPp = 1.0 / (2 * (1 - 0.40 * 0.40) / 3.3e9);
// xi_n = 0.05 -> alpha = sqrt(4.5) 0.05 = 0.1061: e and tau(alpha)/tau(0) interpolated in
// ../shared/validation/analytic_damped_hertz_restitution_vs_alpha.csv (0.1 -> 0.868805,
// 3.26638; 0.2 -> 0.754181, 3.32131; tau(0) = 3.21807).
inline const double kAlpha = std::sqrt(4.5) * 0.05;
/// Restitution coefficient of the damped contact at xi_n = 0.05.
inline const double kE = 0.868805 + (kAlpha - 0.1) / 0.1 * (0.754181 - 0.868805);
inline const double kTauRatio = (3.26638 + (kAlpha - 0.1) / 0.1 * (3.32131 - 3.26638)) / 3.21807;

/// Contact time of one particle pair carrying m_kl, l_kl = l0 / 2, impact speed v, damped:
/// t_c = 2.87 (m_kl^2 / (l_kl E_kl^2 v))^(1/5) tau(alpha)/tau(0) [s].
inline double contact_time(double m_kl, double modulus, double v, double l0) {
  return 2.87 * std::pow(m_kl * m_kl / (0.5 * l0 * modulus * modulus * v), 0.2) * kTauRatio;
}

}  // namespace floe_test::hertz
