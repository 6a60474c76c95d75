// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/body_store.hpp"
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Largest gain of the floes' mechanical energy over its initial value [J], over the output
/// times so far: E = sum over free bodies of 1/2 m |v|^2 + 1/2 w . L - m g . r_cm. A resting or
/// colliding system of floes must never gain energy (contacts only dissipate); a positive
/// value beyond round-off means the integration or the contact model creates it.
class EnergyGain final : public engine::SystemBase<EnergyGain> {
 public:
  static constexpr std::string_view kName = "observe/energy_gain";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit EnergyGain(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;
  /// Body records only (the same on every rank).
  bool runs_on_ranks() const override { return true; }

  static double mechanical_energy(const engine::BodyStore& bodies, const engine::Vec3& gravity);

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put("initial", initial_), out.put("max_gain", max_gain_); }
  void load(const engine::StateSection& in) override {
    initial_ = in.get<double>("initial"), max_gain_ = in.get<double>("max_gain");
  }
 private:
  std::string name_;
  engine::Vec3 gravity_;
  double initial_ = 0.0, max_gain_ = 0.0;
};

}  // namespace systems::observe
