// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/aggregation_amg.hpp"
#include "systems/common/kernel.hpp"

#include <span>

namespace systems::mps {

/// Pressure Poisson equation (paper Eqs. 14-15; Koshizuka et al. 1999, Ikeda et al. 2001):
///   <lap P>_i - rho alpha_c / dt^2 P_i = gamma rho / dt^2 (n0 - n**_i) / n0,
///   <lap P>_i = 2d / (lambda n0) sum_j (P_j - P_i) w_ij,
/// for fluid, wall and floe-wall particles that are not on the free surface; free-surface
/// particles hold P = 0 (Dirichlet), dummy and floe-inner particles have no pressure and do not
/// appear. Multiplied by -1 the system is symmetric positive definite (lambda from the lattice,
/// w_ij = w_ji); it is solved by conjugate gradients, warm-started from the previous pressure,
/// with deterministic parallel reductions. Preconditioner: `amg` (default; aggregation multigrid
/// V-cycle, see aggregation_amg.hpp: the iteration count stays nearly flat as the particle count
/// grows), `jacobi` (diagonal; iterations grow like N^(1/3)) or `none`.
/// Matrix assembly reuses its arrays step after step (no allocation once sizes settle).
/// alpha_c = 1e-8 m s^2/kg, gamma = 0.01 (Table 4). Units: P in Pa.
/// CG stops at the relative residual |b - A P| / |b| <= `tolerance` (1e-6 by default: chosen
/// from the error-against-run-time study in docs/accuracy.md, "PPE tolerance").
/// Not converging within max_iterations is a numerical failure naming the step.
///
/// Negative pressures are set to zero after the solve (`clamp_negative`, default on). The paper
/// does not say; without it the pressure oscillation of the gamma-relaxed source swings the fluid
/// near the surface to negative pressure, and the minimum-pressure gradient (Eq. 18) then throws
/// surface particles out (seen in scenes/hydrostatic_2d.toml at dt = 2e-4 s). Clamping is the
/// usual MPS practice (Koshizuka & Oka 1996); docs/method.md records the choice.
class PressurePoisson final : public engine::SystemBase<PressurePoisson> {
 public:
  static constexpr std::string_view kName = "mps/pressure_poisson";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  explicit PressurePoisson(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;

  /// The system the last run() assembled and solved, row u for unknown u (CSR of the
  /// off-diagonal entries, the diagonal apart): for comparing solvers on the same matrix.
  struct AssembledSystem {
    std::span<const std::size_t> row_start;
    std::span<const Index> cols;
    std::span<const double> vals, diag, rhs, solution;
  };
  AssembledSystem assembled_system() const { return {row_start_, cols_, vals_, diag_, b_, x_}; }
  /// The AMG preconditioner the last run() set up (its level sizes, for the benchmarks).
  const common::AggregationAmg& preconditioner() const { return amg_; }
  int iterations() const { return iterations_; }


 private:
  friend class PressurePoissonDistributed;  // the same equation and keys, assembled per rank
  /// The constants of -(Eq. 14) at a step dt: the Laplacian's factor, the compressibility term
  /// rho alpha_c / dt^2 and the source's scale gamma rho / dt^2.
  struct RowConstants {
    double laplacian = 0.0, compressibility = 0.0, source = 0.0, n0 = 0.0;
  };
  RowConstants row_constants(double dt) const;
  /// Row i of -(Eq. 14): off_diagonal(j, -a w_ij) for every pressure neighbour j (the caller
  /// keeps those with an unknown; a free-surface neighbour has P_j = 0); returns the diagonal.
  template <class HasPressure, class OffDiagonal>
  static double row(const Interactions& inter, std::size_t i, const RowConstants& k, HasPressure&& has_pressure,
                    OffDiagonal&& off_diagonal) {
    double d = k.compressibility;
    for (std::size_t q = inter.begin(i); q < inter.end(i); ++q) {
      const Index j = inter.index[q];
      if (!has_pressure(j)) continue;  // dummy / inner: no pressure, no term
      const double coef = k.laplacian * inter.weight[q];
      d += coef;
      off_diagonal(j, -coef);
    }
    return d;
  }
  /// The right-hand side of row i: gamma rho / dt^2 (n_i - n0) / n0.
  static double rhs(const RowConstants& k, double n) { return k.source * (n - k.n0) / k.n0; }
  void assemble(engine::StepContext& ctx);
  int solve(engine::StepContext& ctx);
  double apply(const std::vector<double>& x, std::vector<double>& y) const;

  common::FluidParameters fluid_;
  double tolerance_{}, compressibility_{}, relaxation_{};
  long max_iterations_{};
  enum class Preconditioner { Amg, Jacobi, None };
  Preconditioner preconditioner_{};
  bool clamp_negative_{};
  double cell_size_ = 0.0;
  Vec3 origin_ = Vec3::Zero();
  // CSR matrix of the unknowns (off-diagonal part) and its diagonal; kept across steps.
  std::vector<Index> row_of_, particle_of_, row_nnz_;
  std::vector<std::size_t> row_start_;
  std::vector<Index> cols_;
  std::vector<double> vals_, diag_, inv_diag_, b_, x_, r_, z_, p_, q_;
  std::vector<std::array<std::int32_t, 3>> cells_;  // cell (side 2 l0) of each unknown, for the AMG
  common::AggregationAmg amg_;
  common::AggregationAmg::Options amg_options_;
  int iterations_ = 0;
  double residual_ = 0.0;
};

}  // namespace systems::mps
