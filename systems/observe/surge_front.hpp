// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::observe {

/// Leading edge of the water [m]: the largest x of a fluid particle with z in [z_lo, z_hi] and at
/// least `min_neighbours` fluid neighbours, plus l0/2; NaN if there is none. Shared by
/// observe/surge_front and observe/front_arrival.
double front_x(engine::StepContext& ctx, double z_lo, double z_hi, long min_neighbours, double l0);

/// Surge-front position [m]: the largest x reached by fluid on the bed, measured from the back
/// wall, leading edge = last particle centre + l0/2 (so the column's own edge reads its width at
/// t = 0). Fluid counts if it lies within `band` l0 of the bed and has at least `min_neighbours`
/// fluid neighbours within r_e: isolated spray does not. On a wet bed (`still_depth` > 0) the
/// front is the bore's: fluid in a band of `band` l0 starting l0 above the still water.
class SurgeFront final : public engine::SystemBase<SurgeFront> {
 public:
  static constexpr std::string_view kName = "observe/surge_front";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit SurgeFront(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// The front's largest x over owned particles, reduced over the ranks.
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  double origin_x_ = 0.0, bed_z_ = 0.0, z_lo_ = 0.0, z_hi_ = 0.0, l0_ = 0.0;
  long min_neighbours_{};
  int ranks_ = 1;
};

}  // namespace systems::observe
