// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/observe/gauge.hpp"
#include "systems/observe/wave_record.hpp"

namespace systems::observe {

/// Reflection coefficient K_r = a_R / a_I of a regular wave, by the two-gauge method of Goda &
/// Suzuki (1976, Proc. 15th Coastal Eng. Conf.): the levels at x1 and x2 sampled at the output
/// times, each gauge's complex amplitude at the wave's frequency over the last whole periods in
/// the window (wave_record.hpp, `harmonic`), and the incident and reflected amplitudes from the
/// linear system of two progressive waves, k from the dispersion relation. Dimensionless. Also
/// writes the incident and reflected heights `<name>_Hi_m`, `<name>_Hr_m` [m]. Goda & Suzuki
/// advise 0.05 lambda < |x2 - x1| < 0.45 lambda (away from sin(k dx) = 0); other spacings are refused.
class Reflection final : public engine::SystemBase<Reflection> {
 public:
  static constexpr std::string_view kName = "observe/reflection";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit Reflection(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  bool runs_on_ranks() const override { return true; }
  void save(engine::StateSection& out) const override { first_.save(out, "gauge1"), second_.save(out, "gauge2"); }
  void load(const engine::StateSection& in) override { first_.load(in, "gauge1"), second_.load(in, "gauge2"); }

 private:
  std::string name_;
  GaugeLine gauge1_, gauge2_;
  ObservationWindow window_;
  TargetWave wave_;
  WaveRecord first_, second_;
  int ranks_ = 1;
};

}  // namespace systems::observe
