// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"

namespace systems::mps {

/// Fluid time step from the CFL condition (paper Eq. 32):  dt_f < C_r l0 / |u_max|.
///
/// Adaptive (no `[time] dt`): dt = C_r l0 / max(u_ref, max_i |u_i|), where u_ref is the scene's
/// velocity scale `[time] max_velocity` (the paper takes Ritter's 2 sqrt(g H_up)); the step
/// shrinks if the flow ever runs faster than u_ref. Fixed (`[time] dt = ...`): the value is refused
/// at load if it breaks Eq. 32 for u_ref, and the run stops with a numerical failure if the
/// Courant number max|u| dt / l0 ever exceeds 1. `dt_spacing` makes a fixed step scale with the
/// spacing (dt l0 / dt_spacing: Table 4's 1.25e-4 s at l0 = 2 mm is an effective Courant number
/// of 0.152 on u_max = 2.43 m/s, kept at every l0), and `dt_cap = "courant"` shortens it to Eq. 32's
/// C_r l0 / max|u| wherever the flow runs faster than C_r l0 / dt (the paper scenes' rule: the
/// paper steps at its fixed Δt_f and requires Eq. 32). Units: s, m/s. C_r = 0.2 in the paper (Table 4).
class TimeStep final : public engine::SystemBase<TimeStep> {
 public:
  static constexpr std::string_view kName = "mps/time_step";
  static constexpr engine::Phase kPhase = engine::Phase::Begin;
  explicit TimeStep(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;

  bool runs_on_ranks() const override { return true; }

 private:
  double courant_{}, u_ref_ = 0.0, fixed_dt_ = 0.0, l0_ = 0.0, viscous_limit_ = 0.0;
  double given_dt_ = 0.0, given_spacing_ = 0.0;  ///< `dt` and `dt_spacing` as written (0: no dt_spacing)
  bool capped_ = false;                          ///< dt_cap = "courant"
  engine::SceneInfo scene_;
};

}  // namespace systems::mps
