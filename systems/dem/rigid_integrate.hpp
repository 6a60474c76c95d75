// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/body_store.hpp"
#include "engine/registry/registry.hpp"

namespace systems::dem {

/// Newton and Euler equations of every free rigid body (paper Eqs. 3-4), then its particles
/// placed by the rigid transform.
///   m dv/dt = F_h + m g + F_c,             dr_cm/dt = v,
///   dL/dt   = T_h + T_c,  L = I(t) w,  I(t) = R I_body R^T,   dq/dt = 1/2 (0, w) q.
/// Integrating the angular momentum L in the world frame and recovering w = I(t)^-1 L is the
/// Euler equation I dw/dt + w x (I w) = T with its gyroscopic term built in, and keeps L of a
/// torque-free body exact. The orientation is a unit quaternion advanced by the exact rotation
/// exp(w dt / 2); after the update each particle sits at r_cm + R offset and moves with
/// v + w x (R offset). Forces and torques are taken from the body record (hydrodynamic and
/// contact parts, held over the step); gravity is added here. Units: SI.
/// Semi-implicit (symplectic) Euler: velocities first, then positions with the new velocities.
/// Inside dem/subcycle the step is the sub-step dt_s of Eq. 33 (resource DemSubStep).
class RigidIntegrate final : public engine::SystemBase<RigidIntegrate> {
 public:
  static constexpr std::string_view kName = "dem/rigid_integrate";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit RigidIntegrate(engine::SystemArgs& args) : gravity_(args.scene.gravity) {}
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Every rank advances every body alike (their loads are combined over the ranks first) and
  /// places the body's particles it holds, owned and ghosts.
  bool runs_on_ranks() const override { return true; }

  /// Advances one body by dt (exposed for tests and for the sub-cycle).
  static void advance(engine::Body& b, const engine::Vec3& gravity, double dt);

 private:
  engine::Vec3 gravity_;
};

}  // namespace systems::dem
