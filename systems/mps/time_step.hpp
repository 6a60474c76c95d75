// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"
#include "systems/components/mps.hpp"

namespace systems::mps {

/// Fluid time step from the CFL condition (paper Eq. 32):  dt_f < C_r l0 / |u_max|.
///
/// Adaptive (no `[time] dt`): dt = C_r l0 / max(u_ref, max_i |u_i|), where u_ref is the scene's
/// velocity scale `[time] max_velocity` (the paper takes Ritter's 2 sqrt(g H_up)); the step
/// shrinks if the flow ever runs faster than u_ref. Fixed (`[time] dt = ...`): the value is refused
/// at load if it breaks Eq. 32 for u_ref, and the run stops with a numerical failure if the
/// Courant number max|u| dt / l0 ever exceeds 1. Units: s, m/s. C_r = 0.2 in the paper (Table 4).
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
  double courant_ = 0.2, u_ref_ = 0.0, fixed_dt_ = 0.0, l0_ = 0.0, viscous_limit_ = 0.0;
  engine::SceneInfo scene_;
};

}  // namespace systems::mps
