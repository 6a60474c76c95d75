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
///
/// A wall or floe-wall particle with no fluid particle within r_e is marked dry
/// (FreeSurface::kDry): that step it takes no pressure and is no one's pressure neighbour, as a
/// dummy. The paper's wall particles are "the layer in contact with the fluid" (§4.1); a
/// solid's dry particles kept as unknowns are Dirichlet P = 0 nodes (a thin paddle's dry back,
/// 2 l0 from its wet face, inside r_e = 2.1 l0) or take the Laplacian's average between wet and
/// dry (a box's bottom row and the bed under it), and either way pull the wet wall particles'
/// pressure below the water's. The fluid next to them then sees a low-pressure neighbour
/// through P^_i (Eq. 18) and is drawn towards it: in 3D the corner particle in front of a
/// paddle or box standing on the bed sank into the corner and leaked under it
/// (docs/waves.md, "The paddle's foot"). Which particles are dry is decided each step, so a
/// bed a moving paddle uncovers becomes wet as the water reaches it.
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
  bool wet_walls_only_ = true;
};

}  // namespace systems::mps
