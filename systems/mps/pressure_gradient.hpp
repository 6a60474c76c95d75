// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

#include <algorithm>

namespace systems::mps {

/// First-order corrected pressure gradient with the minimum-pressure stabiliser (paper Eq. 18;
/// Wang et al. 2017):
///   <grad P>_i = C_i^{-1} sum_j (P_j - P^_i) / |r_ij|^2 r_ij w_ij,
///   C_i = sum_j w_ij (r_ij / |r_ij|) (r_ij / |r_ij|)^T,   P^_i = min(P_i, min_j P_j),
/// over the pressure particles j (fluid, wall, floe wall) within r_e. With P^_i = P_i the
/// operator is exact for linear fields; the minimum makes every pair repulsive. Where C_i is
/// singular (a particle with neighbours on one line or plane only) the standard MPS gradient
/// d / n0 sum_j (P_j - P^_i) / |r_ij|^2 r_ij w_ij is used instead. Units: Pa/m.
///
/// `form = "conservative"` replaces Eq. 18 by the momentum-conserving pair form
///   <grad P>_i = d / n0 sum_j (P_i + P~_j) / |r_ij|^2 r_ij w_ij,
/// over every neighbour within r_e, where P~_j = P_j for fluid, wall and floe-wall particles and
/// P~_j = P_i for dummy and floe-inner particles (they carry no pressure and complete the
/// support, so sum_j r_ij w_ij / r^2 = 0 in a full support and the pair term (P_i + P~_j) is not
/// a net push). The force on i from j, -m_i / rho <grad P>_ij, is minus the force on j from i
/// (equal particle volumes l0^d), so fluid-floe pairs exchange momentum exactly: the floes then
/// take the reaction of the pairs (couple/pressure_force, same form), and the run reports the
/// fluid's total force from the floes as `fluid_force_from_floes_{x,y,z}` [N, N/m in 2D].
/// Exact on a regular lattice for linear fields (d / n0 sum_j e e^T w = I there); not first-order
/// consistent on a disordered one, where the pair term acts as a repulsion (pressures are >= 0,
/// mps/pressure_poisson's clamp). The SPH momentum equation of DualSPHysics has this property.
class CorrectedPressureGradient final : public engine::SystemBase<CorrectedPressureGradient> {
 public:
  static constexpr std::string_view kName = "mps/pressure_gradient";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;
  explicit CorrectedPressureGradient(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;

  /// The gradient at particle i; `stabilise` = false uses P^_i = P_i (exact on linear fields).
  static Vec3 gradient(std::size_t i, std::span<const Vec3> pos, std::span<const double> p,
                       const Interactions& inter, engine::IndexRange pressure_rows, engine::IndexRange floe_rows,
                       int dim, double n0, double l0, bool stabilise);

  /// Reads `form` from this system's table: "corrected" (Eq. 18) or "conservative"; the
  /// coupling reads it too, so its force is the pairs' reaction exactly when the form is.
  static bool read_conservative(engine::ConfigTable& params);

  /// Pair term of the conservative form, (P_i + P~_j) w_ij / |r_ij|^2 r_ij: the force on i from j
  /// is -(d / n0) l0^d times this.
  static Vec3 conservative_pair(double pi, double pj, bool j_has_pressure, const Vec3& rij, double w, double l0) {
    const double pt = j_has_pressure ? pj : pi;
    return ((pi + pt) * w / clamped_r2(rij, l0)) * rij;
  }

  /// |r_ij|^2, at least (1e-3 l0)^2: the clamp of the kernel (common/kernel.hpp), so two coincident
  /// particles give a zero pair term (r_ij = 0 has no direction) instead of 0/0 = NaN.
  static double clamped_r2(const Vec3& rij, double l0) {
    const double floor = 1e-3 * l0;
    return std::max(rij.squaredNorm(), floor * floor);
  }

 private:
  common::FluidParameters fluid_;
  bool stabilise_{};
  bool conservative_{};
  double volume_ = 0.0;                 ///< l0^d: the fluid particle's volume
  std::vector<Vec3> floe_share_;        ///< per fluid row: the force it gets from floes (conservative)
};

}  // namespace systems::mps
