// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/observe/wave_record.hpp"

namespace systems::observe {

/// A floe's response to a regular wave over a window, from its centre of mass and orientation
/// sampled at the output times. `quantity`:
///  - heave_amplitude [m], surge_amplitude [m]: the amplitude of z, of x, at the wave's frequency
///    (the modulus of the harmonic over the last whole periods in the window, its least-squares
///    trend removed first: the drift under the surge);
///  - pitch_amplitude [rad]: the same for the rotation about y;
///  - drift_velocity [m/s]: the slope of the least-squares line through x over those periods,
///    to compare with the Stokes drift at the surface (waves/wave_theory.hpp).
/// The small-floe limit: heave -> H/2 and surge -> (H/2) / tanh(kh), the orbit of the surface.
class FloeMotion final : public engine::SystemBase<FloeMotion> {
 public:
  static constexpr std::string_view kName = "observe/floe_motion";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit FloeMotion(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Body records only (the same on every rank).
  bool runs_on_ranks() const override { return true; }
  void save(engine::StateSection& out) const override { record_.save(out, "motion"); }
  void load(const engine::StateSection& in) override { record_.load(in, "motion"); }

 private:
  enum class Quantity { Heave, Surge, Pitch, Drift };
  std::string name_;
  Quantity quantity_ = Quantity::Heave;
  std::size_t body_ = 0;
  ObservationWindow window_;
  TargetWave wave_;
  WaveRecord record_;
};

}  // namespace systems::observe
