// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/body_store.hpp"
#include "engine/registry/registry.hpp"

#include <vector>

namespace systems::couple {

/// Hydrodynamic force and torque on each floe from the pressure of its wall particles (paper
/// §4.4, Eqs. 30-31):
///   F_h = - sum_k P_k (l0)^(d-1) n_k,    T_h = - sum_k (r_k - r_cm) x P_k (l0)^(d-1) n_k.
/// Discretisation details the paper leaves open (the first two make the force exact on a prescribed
/// hydrostatic field):
///  * the surface: each wall particle contributes the lattice-cell faces it exposes (WallArea:
///    one outward axis on a face, two on an edge, three at a corner), so the contributions close
///    the surface and a uniform pressure gives no force; one area l0^(d-1) along the bisector at
///    edges and corners, as written, misses part of the faces' area;
///  * where the pressure acts: P_k is the solution at the particle, half a spacing inside the
///    floe; on each exposed face it is carried to the face centre with the pressure gradient of
///    the fluid moving with the wall, grad P = rho_f (g - a_body) (the moving-wall pressure
///    condition of Adami, Hu & Adams 2012): P_face = P_k + rho_f (g - a_body).n_face l0/2 on
///    wet particles (P_k > 0) only, with a_body the body's mean acceleration over the last
///    fluid step, (v(t_n) - v(t_n-1)) / (t_n - t_n-1) (0 at the first step and for a held
///    floe). That is the wall motion this step's pressure was solved against: the PPE sees the
///    body only through its particles' positions and velocities at the step's start. It is
///    g + (F_h + mean F_c)/m with the contact force averaged over the sub-steps; the contact
///    force of the last DEM sub-step alone (used before) turned a contact spike shorter than
///    the fluid step, which the fluid never saw, into a hydrodynamic force for the whole next
///    step whenever the step happened to end inside the spike. The centre-of-mass
///    acceleration only: the rotation's part at the face is neglected. Taking P_k at the
///    centre instead puts the bottom and top a spacing closer together: a block of height H
///    feels (H - l0)/H of its buoyancy (tests/systems/test_pressure_force.cpp measures both on
///    a prescribed field).
///  * the datum (`surface_head`, default false; the wave scenes set it): the PPE puts P = 0 at
///    the surface particles' centres, half a spacing below the water's top, so every wet
///    particle's pressure lacks the head of that half spacing, rho |g| l0/2 in still water (a
///    still tank's bed pressure is low by l0/(2h): docs/validation.md). The fluid does not feel
///    it (only pressure differences move it), but a floe does, through the dry part of its
///    surface: without it a floating block rides 0.4-0.45 l0 deeper than Archimedes' draft at
///    every spacing tried (docs/accuracy.md, float_draft_2d), and at l0 = 1 cm a 3 cm floe rode
///    awash in waves. With it each wet face takes P_face + rho |g| l0/2, and the block floats at
///    its draft to 0.06 l0 (2D) and 0.03 l0 (3D). Not the default: a block held in still water
///    then feels 2.7 % more than Archimedes' force at l0 = 1.25 mm, where it felt 1.2 % less
///    (the missing head had partly hidden an excess of the held block's pressure: docs/method.md,
///    choice 21b).
///    In moving water the surface's pressure gradient is rho (g - a),
///    so the datum is off by rho |a| l0/2 there: |g| is the still-water value, not the body's
///    acceleration, which is the floe's own and spikes at contacts.
/// `[system."couple/pressure_force"] pressure_at = "particles"` gives Eq. 30 as written instead
/// (P_k at the particle, one area l0^(d-1) along its normal n_k): the paper scenes' default, so
/// that they run the paper's model; "faces" (the two details above) is the default elsewhere.
/// Runs after the pressure of the step is known and before dem/subcycle, which holds F_h and
/// T_h fixed over the sub-steps (Eq. 33). Viscous shear on the floe is neglected, as in the
/// paper. Units: N, N m (N/m, N m/m in 2D).
///
/// With `[system."mps/pressure_gradient"] form = "conservative"` the floe instead takes the
/// reaction of the fluid's pair forces: F_h = sum over fluid i and floe particles j (wall and
/// inner) of l0^d d/n0 (P_i + P~_j) w_ij r_ij / |r_ij|^2, T_h = sum (r_j - r_cm) x that, the
/// same pair terms the fluid's momentum equation uses, so the fluid's force from the floes is
/// minus theirs to round-off (action and reaction; Eqs. 30-31 and Eq. 18 are not pairwise, so
/// the paper's coupling balances only approximately). Either way the run reports the floes'
/// total force as `floe_force_{x,y,z}`.
///
/// `collision_reaction = true` (floe's default) adds the reaction of the fluid's collisions with the floes'
/// particles (mps/collision, Eqs. 11-13; FloeCollisions): F_c = sum over the colliding pairs
/// of -m du_i / dt, T_c = sum (r_j - r_cm) x that. The collision model is what keeps fluid off
/// a solid where the pressure gradient does not; where the flow stops against a floe it takes
/// a share of the fluid's momentum that Eq. 30 never gives the floe (a held column in a 3D
/// dam break: 37 % of the pressure force at l0 = 2 cm, 20 % at 1 cm). The paper scenes set it
/// false (Eq. 30 as written); docs/validation.md, "The push on a body", measures both.
class PressureForce final : public engine::SystemBase<PressureForce> {
 public:
  static constexpr std::string_view kName = "couple/pressure_force";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;  // before mps/correction moves the fluid
  explicit PressureForce(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  void setup(engine::StepContext& ctx) override;
  std::string describe() const override;
  /// Each rank sums over the floe-wall particles (or, with the pair reaction, the fluid rows) it
  /// owns; the per-body sums are combined over the ranks in rank order (the same bits on all).
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put_vector("last_velocity", last_velocity_), out.put("last_time", last_time_); }
  void load(const engine::StateSection& in) override {
    in.get_vector("last_velocity", last_velocity_), last_time_ = in.get<double>("last_time");
  }
 private:
  void wall_pressure(engine::StepContext& ctx);
  void pair_reaction(engine::StepContext& ctx);
  void add_collision_reaction(engine::StepContext& ctx);
  /// Fills body_of_ for the floe particles this process holds; returns their range.
  engine::IndexRange map_floe_particles(engine::StepContext& ctx);
  /// Mean acceleration of body `body` over the last fluid step [m/s^2] (0 without history).
  engine::Vec3 mean_acceleration(const engine::Body& b, std::size_t index, double now) const;
  std::vector<engine::Vec3> last_velocity_;  ///< per body: its velocity at the last run
  double last_time_ = 0.0;                   ///< clock time of the last run [s]
  double l0_, density_, n0_;
  int dim_, ranks_;
  std::vector<char> floe_;  ///< per body: 1 for a floe (its particles are floe-wall and inner)
  void sum_over_ranks(engine::StepContext& ctx);
  bool pair_reaction_{};
  bool surface_head_ = false;
  bool at_particles_{};  ///< pressure_at = "particles": Eq. 30 as written
  bool collision_reaction_{};  ///< the floes take the reaction of the fluid's collisions too
  std::vector<int> body_of_;  ///< per floe particle (from the first floe row): its body, or -1
  engine::Vec3 gravity_;
};

}  // namespace systems::couple
