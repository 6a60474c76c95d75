// SPDX-License-Identifier: MIT
#pragma once
/// @file The MPS kernel and the constants of a full lattice support.
///
/// Weight (Koshizuka & Oka 1996; paper Eq. 8):  w(r) = r_e / r - 1 for r <= r_e, else 0.
/// n0 (pnd^0) and lambda (Eq. 10) are evaluated once on a full d-dimensional lattice of spacing
/// l0, as the paper's text says ("fully compact support with an initial cubic arrangement").
/// Using the lattice lambda (not a per-particle lambda_i) keeps the PPE matrix symmetric, so it
/// can be solved with conjugate gradients; see docs/method.md.
#include "engine/registry/registry.hpp"

#include <cmath>

namespace systems::common {

struct Kernel {
  int dim = 3;
  double l0 = 0.0, re = 0.0;
  double n0 = 0.0, lambda = 0.0;

  /// w(r); r is clamped at 1e-3 l0 so two coincident particles give a large finite weight.
  double weight(double r) const {
    if (r >= re) return 0.0;
    return weight_inside(r);
  }
  /// w(r) for r < r_e, without the test: loops that weigh entries beyond r_e too (and mask
  /// them) call it to stay branch-free. Finite for every r >= 0.
  double weight_inside(double r) const { return re / std::max(r, 1e-3 * l0) - 1.0; }
  /// 2d / (lambda n0): the factor of the Laplacian model (Eqs. 7, 15) [1/m^2].
  double laplacian_factor() const { return 2.0 * dim / (lambda * n0); }

  static Kernel on_lattice(int dim, double l0, double re) {
    Kernel k{dim, l0, re, 0.0, 0.0};
    const int m = static_cast<int>(std::ceil(re / l0)) + 1;
    double sw = 0.0, sr2w = 0.0;
    for (int i = -m; i <= m; ++i)
      for (int j = (dim == 3 ? -m : 0); j <= (dim == 3 ? m : 0); ++j)
        for (int l = -m; l <= m; ++l) {
          if (i == 0 && j == 0 && l == 0) continue;
          const double r = l0 * std::sqrt(double(i * i + j * j + l * l));
          const double w = k.weight(r);
          sw += w;
          sr2w += r * r * w;
        }
    k.n0 = sw;
    k.lambda = sr2w / sw;
    return k;
  }
};

/// `[fluid] density`, rho_f [kg/m^3]: read by the MPS systems and by a floe placed on the water
/// by its waterline (Archimedes), with one default and one doc.
inline double read_fluid_density(engine::ConfigTable& root) {
  return root.table("fluid", "properties of the fluid (paper Table 2)")
      .get_real("density", 1000.0, engine::Bounds::open_closed(0.0, 1e5),
                "rho_f [kg/m^3] (up to 1e5: beyond any liquid, and the pressures overflow)");
}

/// Physical and numerical parameters of the fluid shared by the MPS systems (Tables 2 and 4).
struct FluidParameters {
  double density{};    ///< rho_f [kg/m^3]
  double viscosity{};  ///< nu_f [m^2/s]
  double re_ratio{};   ///< r_e / l0 (the keys' defaults are in read() below)
  Kernel kernel;

  /// Reads [fluid] and [mps] of the scene. Every MPS system calls this, so the keys are shared.
  static FluidParameters read(engine::SystemArgs& a) {
    FluidParameters p;
    p.density = read_fluid_density(a.root);
    auto fluid = a.root.table("fluid", "properties of the fluid (paper Table 2)");
    p.viscosity = fluid.get_real("viscosity", 1e-6, engine::Bounds::non_negative(), "kinematic viscosity nu_f [m^2/s]");
    auto mps = a.root.table("mps", "parameters shared by the MPS systems (paper Table 4)");
    p.re_ratio = mps.get_real("effective_radius", 2.1, engine::Bounds::closed(1.5, 4.0), "r_e / l0");
    p.kernel = Kernel::on_lattice(a.scene.dimension, a.scene.spacing, p.re_ratio * a.scene.spacing);
    return p;
  }
};

}  // namespace systems::common
