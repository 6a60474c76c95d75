// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::observe {

/// Pressure at a point [Pa], interpolated from the fluid particles within r_e by a weighted
/// linear least-squares fit (weights w_ij of Eq. 8). The fit is exact for a linear field, so a
/// probe on a wall is not biased by the half spacing between the wall and the first fluid layer
/// (hydrostatic pressure is linear). No fluid within r_e reads 0 Pa.
class ProbePressure final : public engine::SystemBase<ProbePressure> {
 public:
  static constexpr std::string_view kName = "observe/probe_pressure";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit ProbePressure(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Sums (or the largest value) over owned particles, reduced over the ranks.
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  Vec3 at_;
  common::Kernel kernel_;
  int ranks_ = 1;
};

}  // namespace systems::observe
