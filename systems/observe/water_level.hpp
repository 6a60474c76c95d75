// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/observe/gauge.hpp"

namespace systems::observe {

/// Water level at a gauge [m]: the top of the highest connected fluid particle (centre + l0/2)
/// within l0 of the gauge line x (and y in 3D); spray is excluded as for the surge front.
/// No water at the gauge reads the bed height `bed_z`.
class WaterLevel final : public engine::SystemBase<WaterLevel> {
 public:
  static constexpr std::string_view kName = "observe/water_level";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit WaterLevel(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Sums (or the largest value) over owned particles, reduced over the ranks.
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  GaugeLine gauge_;
  int ranks_ = 1;
};

}  // namespace systems::observe
