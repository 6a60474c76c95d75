// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::mps {

/// Explicit prediction of the fluid (paper Eqs. 5-7):
///   u*_i = u_i + dt [ nu <lap u>_i + g ],   r*_i = r_i + dt u*_i,
///   <lap u>_i = 2d / (lambda n0) sum_j (u_j - u_i) w_ij   (Koshizuka & Oka 1996).
/// j runs over every neighbour (fluid, wall, dummy, floe): solid particles carry the velocity of
/// their solid, which gives the no-slip condition. Only fluid particles move. Units: SI.
class Prediction final : public engine::SystemBase<Prediction> {
 public:
  static constexpr std::string_view kName = "mps/prediction";
  static constexpr engine::Phase kPhase = engine::Phase::Predict;
  explicit Prediction(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;

 private:
  common::FluidParameters fluid_;
  Vec3 gravity_;
};

}  // namespace systems::mps
