// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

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
  /// Body records only (the same on every rank).
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put_vector("sums", std::vector<double>{n_, st_, sv_, stt_, stv_}); }
  void load(const engine::StateSection& in) override {
    std::vector<double> s;
    in.get_vector("sums", s);
    if (s.size() != 5) throw engine::CheckpointError("slide_accel: 5 sums expected (damaged)");
    n_ = s[0], st_ = s[1], sv_ = s[2], stt_ = s[3], stv_ = s[4];
  }
 private:
  std::string name_;
  engine::Index body_ = 0;
  engine::Vec3 direction_;
  double t_begin_, t_end_;
  double n_ = 0, st_ = 0, sv_ = 0, stt_ = 0, stv_ = 0;
};

}  // namespace systems::observe
