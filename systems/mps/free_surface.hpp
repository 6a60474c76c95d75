// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"

namespace systems::mps {

/// Free-surface detection by the neighbourhood particles centroid deviation, NPCD (paper
/// Eqs. 28-29; Tsukamoto et al. 2016). Particle i (fluid, wall or floe wall) is on the free
/// surface, and gets the Dirichlet condition P = 0, when both
///   n_i < beta n0   and   sigma_i = | sum_j w_ij r_ij | / sum_j w_ij > rho_c l0,
/// i.e. its support is deficient *and* lopsided. beta = 0.97, rho_c = 0.2 (Table 4).
/// Reports the mean number-density error |n_i - n0| / n0 over the interior fluid.
class FreeSurfaceDetection final : public engine::SystemBase<FreeSurfaceDetection> {
 public:
  static constexpr std::string_view kName = "mps/free_surface";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  explicit FreeSurfaceDetection(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  /// Every particle (ghosts too) computed alike; the halo refresh after it makes the ghosts exact.
  bool runs_on_ranks() const override { return true; }
  void run(engine::StepContext& ctx) override;

 private:
  common::FluidParameters fluid_;
  double beta_{}, deviation_{};
};

}  // namespace systems::mps
