// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::observe {

/// Relative fluid volume error: the mean of n0 / n_i - 1 over the fluid particles off the free
/// surface. Particles carry fixed mass, so this is the relative change of the fluid's volume
/// (the initial lattice reads exactly 0); surface particles are left out because their number
/// density is deficient by construction, not by compression. So are particles with n_i < n0/2
/// that NPCD (Eq. 28) keeps off the surface because their few neighbours sit symmetrically
/// (a one-particle sheet, two particles either side of a thin jet): their n_i counts missing
/// neighbours, not expansion, and one of them alone (n_i -> 0) would swamp the mean.
/// Compression in one place and expansion in another cancel in that mean, so the observer also
/// reports `<name>_abs`, the mean of |n_i / n0 - 1| over the same particles, which cannot.
class VolumeError final : public engine::SystemBase<VolumeError> {
 public:
  static constexpr std::string_view kName = "observe/volume_error";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit VolumeError(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Sums (or the largest value) over owned particles, reduced over the ranks.
  bool runs_on_ranks() const override { return true; }

 private:
  std::string name_;
  common::Kernel kernel_;
  int ranks_ = 1;
};

}  // namespace systems::observe
