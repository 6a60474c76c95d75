// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/mps/kernel.hpp"

namespace systems::mps {

/// First-order corrected pressure gradient with the minimum-pressure stabiliser (paper Eq. 18;
/// Wang et al. 2017):
///   <grad P>_i = C_i^{-1} sum_j (P_j - P^_i) / |r_ij|^2 r_ij w_ij,
///   C_i = sum_j w_ij (r_ij / |r_ij|) (r_ij / |r_ij|)^T,   P^_i = min(P_i, min_j P_j),
/// over the pressure particles j (fluid, wall, floe wall) within r_e. With P^_i = P_i the
/// operator is exact for linear fields; the minimum makes every pair repulsive. Where C_i is
/// singular (a particle with neighbours on one line or plane only) the standard MPS gradient
/// d / n0 sum_j (P_j - P^_i) / |r_ij|^2 r_ij w_ij is used instead. Units: Pa/m.
class PressureGradientOp final : public engine::SystemBase<PressureGradientOp> {
 public:
  static constexpr std::string_view kName = "mps/pressure_gradient";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;
  explicit PressureGradientOp(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;

  /// The gradient at particle i; `stabilise` = false uses P^_i = P_i (exact on linear fields).
  static Vec3 gradient(std::size_t i, std::span<const Vec3> pos, std::span<const double> p,
                       const Interactions& inter, engine::IndexRange pressure_rows, engine::IndexRange floe_rows,
                       int dim, double n0, bool stabilise);

 private:
  FluidParameters fluid_;
  bool stabilise_ = true;
};

}  // namespace systems::mps
