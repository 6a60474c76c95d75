// SPDX-License-Identifier: MIT
#pragma once
#include "engine/core/types.hpp"
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Mechanical energy of the water [J; J per metre of depth in 2D]: E = Σ_fluid m (|u|²/2 − g·x),
/// m = ρ_f l0^d, and the largest gain over its value at t = 0 so far, `<name>_gain` (a closed tank
/// must not gain energy: viscosity and the MPS operators only dissipate it). For long sloshing
/// runs and the stability suite.
class FluidEnergy final : public engine::SystemBase<FluidEnergy> {
 public:
  static constexpr std::string_view kName = "observe/fluid_energy";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit FluidEnergy(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put("first", first_), out.put("max_gain", max_gain_); }
  void load(const engine::StateSection& in) override {
    first_ = in.get<double>("first"), max_gain_ = in.get<double>("max_gain");
  }
 private:
  double energy(engine::StepContext& ctx) const;
  std::string name_, gain_name_;
  engine::Vec3 gravity_;
  double particle_mass_ = 0.0, first_ = 0.0, max_gain_ = 0.0;
};

}  // namespace systems::observe
