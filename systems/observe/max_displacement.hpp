// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

#include <vector>

namespace systems::observe {

/// Largest displacement of every floe along one axis over [0, t_end] [m]: max |x(t) − x(0)| of
/// its centre of mass, sampled at the output times (the paper's Fig. 16: the maximum
/// longitudinal displacement of each block over 0–1.5 s). Writes one value per floe, named
/// `<name>_<label>` (name = "max_dx" gives max_dx_A1, max_dx_B1, ...).
class MaxDisplacement final : public engine::SystemBase<MaxDisplacement> {
 public:
  static constexpr std::string_view kName = "observe/max_displacement";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit MaxDisplacement(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Body records only (the same on every rank).
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put_vector("start", start_), out.put_vector("max", max_); }
  void load(const engine::StateSection& in) override {
    in.get_vector("start", start_), in.get_vector("max", max_);
  }
 private:
  std::vector<std::string> names_;
  std::vector<double> start_, max_;
  std::vector<std::size_t> body_;  // each floe's body record
  int axis_ = 0;
  double t_end_ = 0.0;
};

}  // namespace systems::observe
