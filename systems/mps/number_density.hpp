// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::mps {

/// Particle number density after prediction and collision (paper Eq. 9):
///   n_i = sum_{j, |r_ij| < r_e} w(|r_ij|),  w(r) = r_e / r - 1  (Eq. 8),
/// for every particle with a neighbour row (fluid, wall, floe wall); j runs over all kinds
/// (dummy and floe-inner particles complete the density of wall particles, §4.3).
/// Also records the interacting pairs and their weights (resource `interactions`), which the
/// free-surface test, the PPE and the pressure gradient reuse. Dimensionless.
class NumberDensitySum final : public engine::SystemBase<NumberDensitySum> {
 public:
  static constexpr std::string_view kName = "mps/number_density";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  explicit NumberDensitySum(engine::SystemArgs& args) : fluid_(common::FluidParameters::read(args)) {}
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;

 private:
  common::FluidParameters fluid_;
};

}  // namespace systems::mps
