// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

#include <vector>

namespace systems::observe {

/// Largest distance any floe's centre of mass has moved from where it started [m], over the
/// output times so far (every floe, or the one named by `body`). For resting scenes: a body at
/// rest must stay within a small fraction of a spacing.
class Drift final : public engine::SystemBase<Drift> {
 public:
  static constexpr std::string_view kName = "observe/drift";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit Drift(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Body records only (the same on every rank).
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put_vector("start", start_), out.put("max", max_); }
  void load(const engine::StateSection& in) override {
    in.get_vector("start", start_), max_ = in.get<double>("max");
  }
 private:
  std::string name_;
  engine::Index body_ = -1;
  std::vector<engine::Vec3> start_;
  double max_ = 0.0;
};

}  // namespace systems::observe
