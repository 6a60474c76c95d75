// SPDX-License-Identifier: MIT
#pragma once
#include "engine/system/registry.hpp"

namespace systems::observe {

/// Sliding acceleration of a floe along a direction [m/s^2]: the least-squares slope of
/// u_cm . d over the output times in [t_begin, t_end] (d = `direction`, normalised; e.g. down
/// the slope). Reads 0 until two samples exist.
class SlideAccel final : public engine::SystemBase<SlideAccel> {
 public:
  static constexpr std::string_view kName = "observe/slide_accel";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit SlideAccel(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;

 private:
  std::string name_;
  engine::Index body_ = 0;
  engine::Vec3 direction_;
  double t_begin_, t_end_;
  double n_ = 0, st_ = 0, sv_ = 0, stt_ = 0, stv_ = 0;
};

}  // namespace systems::observe
