// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Draft of a floe [m]: the water level at a gauge away from the floe (top of the highest
/// connected fluid particle within l0 of the gauge line, + l0/2, as observe/water_level) minus
/// the floe's lowest point (lowest particle centre - l0/2). Archimedes: d = h rho_s / rho_f for
/// a floe of height h floating flat (../shared/validation/analytic_floating_block_draft.csv).
class Draft final : public engine::SystemBase<Draft> {
 public:
  static constexpr std::string_view kName = "observe/draft";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit Draft(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;

 private:
  std::string name_;
  engine::Index body_ = 0;
  double x_ = 0.0, y_ = 0.0, l0_ = 0.0;
  int dim_ = 3;
};

}  // namespace systems::observe
