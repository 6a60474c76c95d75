// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::mps {

/// Pressure correction of the fluid (paper Eqs. 16-17):
///   u_i^{t+dt} = u**_i - dt / rho <grad P>_i,   r_i^{t+dt} = r**_i + dt (u_i^{t+dt} - u**_i).
/// Stops the run (numerical failure naming the particle) on a non-finite velocity. Reports the
/// fluid's kinetic energy sum 1/2 rho l0^d |u|^2 [J, or J/m in 2D].
///
/// Quiet start (outside the paper, off by default): with `settle_time` T > 0 the fluid's
/// velocities are damped after the correction while t < T, u <- u exp(-dt / tau), tau =
/// `settle_tau`. A still tank released from its lattice with P = 0 builds its pressure only by
/// compressing (Eq. 14's source), overshoots and rings: the bed pressure swings +-25 % of rho g h
/// at 0.1-0.2 s (2.5 mm; docs/method.md, choice 28). The damping takes the energy out of that ringing while gravity and the pressure
/// settle the column; from T on the method is the paper's. It is for still water before an
/// event: a scene whose solid box starts moving before T, or that has a free floe (free from
/// t = 0), is refused at load (the damping would act on the event too). A dam break that wants
/// a settled reservoir starts its gate after T (`motion_start`).
class Correction final : public engine::SystemBase<Correction> {
 public:
  static constexpr std::string_view kName = "mps/correction";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;
  explicit Correction(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;

 private:
  common::FluidParameters fluid_;
  void refuse_settling_over_an_event(engine::SystemArgs& args) const;
  double settle_time_{}, settle_tau_{};
};

}  // namespace systems::mps
