// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/scene/damping_zone.hpp"

#include <vector>

namespace systems::waves {

/// Absorbing beach: in each `[[damping_zone]]` the fluid's velocity is relaxed towards rest,
///   du/dt = -sigma(x) u,  sigma(x) = sigma_max s^2,  s = (x - x_start) / (x_end - x_start),
/// integrated implicitly over the step, u <- u / (1 + sigma dt) [1/s, m/s], so that it is stable
/// for any sigma dt. The rate grows smoothly from zero so the zone's start reflects little
/// (the relaxation zones of Israeli & Orszag 1981; DualSPHysics's damping zone is the same idea,
/// Altomare et al. 2017, Coast. Eng. 127). It runs before mps/prediction: it damps u^n, so gravity
/// and the pressure still balance inside the zone (damping u* would scale gravity down there).
class DampingZone final : public engine::SystemBase<DampingZone> {
 public:
  static constexpr std::string_view kName = "waves/damping_zone";
  static constexpr engine::Phase kPhase = engine::Phase::Predict;
  explicit DampingZone(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  /// Every fluid particle (ghosts too) computed alike from its own position and velocity.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;

 private:
  std::vector<scene::DampingZone> zones_;
};

}  // namespace systems::waves
