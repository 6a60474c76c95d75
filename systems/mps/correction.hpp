// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/mps/kernel.hpp"

namespace systems::mps {

/// Pressure correction of the fluid (paper Eqs. 16-17):
///   u_i^{t+dt} = u**_i - dt / rho <grad P>_i,   r_i^{t+dt} = r**_i + dt (u_i^{t+dt} - u**_i).
/// Stops the run (numerical failure naming the particle) on a non-finite velocity. Reports the
/// fluid's kinetic energy sum 1/2 rho l0^d |u|^2 [J, or J/m in 2D].
class Correction final : public engine::SystemBase<Correction> {
 public:
  static constexpr std::string_view kName = "mps/correction";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;
  explicit Correction(engine::SystemArgs& args) : fluid_(FluidParameters::read(args)) {}
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;

 private:
  FluidParameters fluid_;
};

}  // namespace systems::mps
