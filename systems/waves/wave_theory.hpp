// SPDX-License-Identifier: MIT
#pragma once
/// @file Linear (Airy) wave theory and wavemaker theory, for the wavemaker, the damping zone and
/// the wave observers. SI units throughout: h water depth [m], T period [s], omega = 2 pi / T
/// [rad/s], k wavenumber [rad/m], g gravity [m/s^2].
///
/// References: Dean & Dalrymple (1991), Water Wave Mechanics for Engineers and Scientists,
/// §3.4 (dispersion) and §6.2 (Biesel's transfer functions for piston and flap wavemakers);
/// Miche (1944) for the breaking limit.

namespace systems::waves {

/// The wavenumber k of the linear dispersion relation omega^2 = g k tanh(k h), by Newton's method
/// from Eckart's approximation (converges in a few iterations for every kh).
double wavenumber(double omega, double depth, double g);

/// The wavenumber of a Stokes wave of height H to third order in ka (a = H/2): its phase speed
/// is c = c0 [1 + (ka)^2 D], D = (9 - 10 s^2 + 9 s^4) / (16 s^4), s = tanh kh, c0 the linear one
/// (Stokes' first definition: no mean Eulerian current; D -> 1/2 in deep water, Stokes 1847;
/// Dean & Dalrymple §11.2). Which amplitude a is (H/2 or the first harmonic's) changes c by
/// O((ka)^4). Solved for k at the given omega: steeper waves are longer.
double stokes3_wavenumber(double omega, double depth, double height, double g);

/// Biesel's transfer function of a piston wavemaker, wave height over stroke (Dean & Dalrymple
/// Eq. 6.13): H / S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh). Tends to kh in shallow water and to 2
/// in deep water.
double piston_height_per_stroke(double kh);

/// The same for a flap hinged at the bed, S its stroke at the still water level (Eq. 6.16):
/// H / S = 4 (sinh kh / kh) (kh sinh kh - cosh kh + 1) / (sinh 2kh + 2kh). Tends to kh / 2 in
/// shallow water and to 2 in deep water.
double flap_height_per_stroke(double kh);

/// The steepest regular wave before it breaks, H / lambda = 0.142 tanh(kh) (Miche 1944).
double breaking_steepness(double kh);

/// Stokes drift at the surface of a linear wave of height H [m/s]:
/// u_s = omega k (H/2)^2 cosh(2kh) / (2 sinh^2 kh).
double surface_stokes_drift(double height, double omega, double k, double depth);

/// Amplitude of the horizontal orbit of a particle at the surface, (H/2) / tanh(kh) [m].
double surface_orbit_surge(double height, double kh);

}  // namespace systems::waves
