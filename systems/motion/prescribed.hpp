// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems::motion {

/// Forced solids: moves every solid with a prescribed velocity history (the gate rising at
/// v_g = 0.4 m/s, paper §2.5) by r <- r + dt v(t) and gives its particles the velocity v(t),
/// so the fluid sees a moving no-slip wall (collision, viscosity, PPE). A solid that turns
/// about a hinge (a flap paddle) is turned instead, r <- h + R(dtheta)(r - h) with dtheta the
/// step's change of its prescribed angle, each particle given (r_new - r)/dt. Only scenes with
/// a moving solid get this system.
class Prescribed final : public engine::SystemBase<Prescribed> {
 public:
  static constexpr std::string_view kName = "motion/prescribed";
  static constexpr engine::Phase kPhase = engine::Phase::Predict;
  explicit Prescribed(engine::SystemArgs&) {}
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;
};

}  // namespace systems::motion
