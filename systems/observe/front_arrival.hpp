// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Time the surge front reaches a wall [s] (the paper's "front reaches the downstream wall",
/// ≈ 0.41 s for its dry-bed cases, §5). The front is observe/surge_front's leading edge on the
/// bed; it has arrived once it is within `within` l0 of `wall_x` (default: the downstream end
/// of the first tank). The time is interpolated linearly between the two output times that
/// bracket the crossing. Until then the value is NaN (`null` in summary.json). On a wet bed
/// (`still_depth` > 0) the front is the bore's: only water higher than the still layer by more
/// than one spacing counts, up to `band` l0 above that.
class FrontArrival final : public engine::SystemBase<FrontArrival> {
 public:
  static constexpr std::string_view kName = "observe/front_arrival";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit FrontArrival(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// The front's largest x over owned particles, reduced over the ranks.
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put("last_t", last_t_), out.put("last_x", last_x_), out.put("arrival", arrival_); }
  void load(const engine::StateSection& in) override {
    last_t_ = in.get<double>("last_t"), last_x_ = in.get<double>("last_x"), arrival_ = in.get<double>("arrival");
  }
 private:
  std::string name_;
  double wall_x_ = 0.0, threshold_ = 0.0, z_lo_ = 0.0, z_hi_ = 0.0, l0_ = 0.0;
  long min_neighbours_{};
  double last_t_ = 0.0, last_x_ = 0.0, arrival_;
  int ranks_ = 1;
};

}  // namespace systems::observe
