// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

namespace systems::observe {

/// Duration of the first contact of a floe [s], to the sub-step: from the sub-step its first
/// pair began to overlap to the first sub-step with no pair in contact. NaN until it has ended.
class ContactTime final : public engine::SystemBase<ContactTime> {
 public:
  static constexpr std::string_view kName = "observe/contact_time";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit ContactTime(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// The contact log only (the same on every rank: dem/contact_force combines it over them).
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  engine::Index body_ = 0;
};

}  // namespace systems::observe
