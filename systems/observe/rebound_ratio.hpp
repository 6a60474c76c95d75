// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Rebound ratio of the first contact of a floe [1]: e = -(u_after . n) / (u_before . n), with
/// u the velocity of the floe's centre of mass relative to `other` (another floe; default: a
/// fixed wall, u relative = u) at the sub-step its first contact began and the one it ended, and
/// n the direction of u_before. NaN until the first contact has ended.
class ReboundRatio final : public engine::SystemBase<ReboundRatio> {
 public:
  static constexpr std::string_view kName = "observe/rebound_ratio";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit ReboundRatio(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// The contact log only (the same on every rank: dem/contact_force combines it over them).
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  engine::Index body_ = 0, other_ = -1;
};

}  // namespace systems::observe
