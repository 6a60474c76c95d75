// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"

namespace systems::couple {

/// Hydrodynamic force and torque on each floe from the pressure of its wall particles (paper
/// §4.4, Eqs. 30-31):
///   F_h = - sum_k P_k (l0)^(d-1) n_k,    T_h = - sum_k P_k (l0)^(d-1) (r_k - r_cm) x n_k,
/// over the floe-wall particles k of the body, n_k their outward unit normal (WallNormal,
/// turned with the body), (l0)^(d-1) the surface each stands for (per metre of depth in 2D).
/// Runs after the pressure of the step is known and before dem/subcycle, which holds F_h and
/// T_h fixed over the sub-steps (Eq. 33). Viscous shear on the floe is neglected, as in the
/// paper. Units: N, N m (N/m, N m/m in 2D).
class PressureForce final : public engine::SystemBase<PressureForce> {
 public:
  static constexpr std::string_view kName = "couple/pressure_force";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit PressureForce(engine::SystemArgs& a) : l0_(a.scene.spacing), dim_(a.scene.dimension) {}
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;

 private:
  double l0_;
  int dim_;
};

}  // namespace systems::couple
