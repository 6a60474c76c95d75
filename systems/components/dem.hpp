// SPDX-License-Identifier: MIT
#pragma once
/// @file Components and resources of the rigid-body (DEM) systems.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"
#include "engine/store/state.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

namespace systems {

using engine::Index;
using engine::as_size;
using engine::Vec3;

/// The body loads the built-in systems write (registered in register_builtin.cpp; a system
/// finds its slot in Body::loads with BodyStore::channel(name)).
inline constexpr std::string_view kHydroLoad = "hydro";      ///< couple/pressure_force, Eqs. 30-31
inline constexpr std::string_view kContactLoad = "contact";  ///< dem/contact_force, Eqs. 19-27

/// Outward unit normal of a solid's wall particle, in its body's frame for floes and in the
/// world frame for tanks and solid boxes (which translate but never turn) [1].
/// Found once from the particle's same-body neighbours (see common/wall_normals.hpp); used for the
/// contact normal (paper rules after Eq. 19) and for the hydrodynamic force (Eqs. 30-31).
struct WallNormal : engine::Component<Vec3> {
  static constexpr std::string_view kName = "wall_normal";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};
/// Sum of the outward unit normals of the lattice-cell faces a wall particle exposes (no
/// same-body neighbour across them), in the same frame as WallNormal [1]: one axis on a face,
/// two on an edge, three at a corner. Times l0^(d-1) it is the particle's share of the body's
/// surface as an area vector, so the shares add up to a closed surface (sum = 0).
struct WallArea : engine::Component<Vec3> {
  static constexpr std::string_view kName = "wall_area";
  static constexpr std::string_view kUnits = "1";
};
/// 1 where a wall particle lies on a face of its solid (not on an edge or a corner), else 0.
struct FaceFlag : engine::Component<std::uint8_t> {
  static constexpr std::string_view kName = "face";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};

/// The sub-step being computed inside dem/subcycle: Delta t_s = Delta t_f / N_dt (Eq. 33).
/// Outside a sub-cycle dt = 0 and systems use the step's dt.
struct DemSubStep {
  static constexpr std::string_view kName = "dem_substep";
  double dt = 0.0;    ///< [s]
  double time = 0.0;  ///< time at the start of this sub-step [s]
  long index = 0, count = 1;  ///< this sub-step of the current plan (a re-plan restarts index at 0)
  long of_step = 0;           ///< sub-steps of this fluid step before this one, over every plan
  // Saved between fluid steps only, where of_step is 0: not part of the checkpoint.
  void save(engine::StateSection& out) const { out.put("dt", dt), out.put("time", time), out.put("index", index), out.put("count", count); }
  void load(const engine::StateSection& in) {
    dt = in.get<double>("dt"), time = in.get<double>("time"), index = in.get<long>("index"), count = in.get<long>("count");
  }
};

/// Candidate contact pairs for one fluid step, built by dem/contact_search with a skin that
/// covers the motion over the step, evaluated every sub-step by dem/contact_force.
/// A slot is one floe-wall particle k and one other body q: the particles of q near k are
/// partners[first .. last); the closest of them at the sub-step is the contact partner l.
struct ContactCandidates {
  static constexpr std::string_view kName = "contact_candidates";
  struct Slot {
    Index k = 0;               ///< floe-wall particle
    Index body_k = 0, body_q = 0;
    Index first = 0, last = 0;  ///< range in partners
    Index group = 0;            ///< index of the body pair (body_k, body_q) in groups
  };
  std::vector<Slot> slots;
  std::vector<Index> partners;
  std::vector<Vec3> tangential;                   ///< per slot: tangential spring displacement delta_t [m]
  std::vector<std::uint64_t> keys;                ///< per slot: id of k << 32 | body_q (to carry delta_t over rebuilds)
  std::vector<std::int32_t> partner_ids;          ///< on several ranks: the partners' particle ids (a migration renumbers them)
  std::vector<std::pair<Index, Index>> groups;    ///< body pairs with candidates
  std::vector<Vec3> com_at_build;                 ///< per body, when built
  std::vector<Eigen::Quaterniond> q_at_build;     ///< per body, when built
  double skin = 0.0;              ///< [m]
  double substep_limit = 1e300;   ///< Eq. 33 bound for the pairs that can touch in the step [s]
  /// Eq. 33 bound for the pairs in contact at the last sub-step, at their speeds then [s]:
  /// dem/contact_force sets it, the sub-cycle plans the rest of the step under it (a contact
  /// can speed up inside the step: a pivoting corner). Within one step only: the step's plan
  /// resets it, so it is not checkpointed.
  double live_limit = 1e300;
  long can_touch = 0;             ///< slots whose gap can close within the step (0: one sub-step)
  long builds = 0;
  bool empty() const { return slots.empty(); }
  bool contact_possible() const { return can_touch > 0; }
  // The contact history (delta_t per slot) and the search's cadence: checkpointed whole.
  void save(engine::StateSection& out) const {
    out.put_vector("slots", slots), out.put_vector("partners", partners), out.put_vector("tangential", tangential);
    out.put_vector("keys", keys), out.put_vector("groups", groups), out.put_vector("com_at_build", com_at_build);
    out.put_vector("q_at_build", q_at_build), out.put_vector("partner_ids", partner_ids);
    out.put("skin", skin), out.put("substep_limit", substep_limit), out.put("can_touch", can_touch), out.put("builds", builds);
  }
  void load(const engine::StateSection& in) {
    in.get_vector("slots", slots), in.get_vector("partners", partners), in.get_vector("tangential", tangential);
    in.get_vector("keys", keys), in.get_vector("groups", groups), in.get_vector("com_at_build", com_at_build);
    in.get_vector("q_at_build", q_at_build), in.get_vector("partner_ids", partner_ids);
    skin = in.get<double>("skin"), substep_limit = in.get<double>("substep_limit");
    can_touch = in.get<long>("can_touch"), builds = in.get<long>("builds");
  }
};

/// First contact of each body, in sub-step resolution (for rebound ratio and contact time):
/// velocity of the centre of mass at the sub-step the contact began and the one it ended.
struct ContactLog {
  static constexpr std::string_view kName = "contact_log";
  struct Entry {
    bool touching = false;
    int contacts_begun = 0, contacts_ended = 0;
    double first_begin = -1.0, first_end = -1.0;  ///< [s]
    Vec3 velocity_before = Vec3::Zero(), velocity_after = Vec3::Zero();
    Vec3 normal = Vec3::Zero();  ///< mean contact normal of the first contact (on the body)
  };
  std::vector<Entry> bodies;
  long active_pairs = 0;  ///< pairs in contact at the last sub-step
  void save(engine::StateSection& out) const { out.put_vector("bodies", bodies), out.put("active_pairs", active_pairs); }
  void load(const engine::StateSection& in) { in.get_vector("bodies", bodies), active_pairs = in.get<long>("active_pairs"); }
};

/// What the structures ([[structure]]) take from the floes' contacts over the current fluid
/// step: dem/contact_force adds, at every sub-step, the reaction -F dt of each pair whose
/// partner body is a structure (and its moment about the structure's centre), starting afresh
/// at the step's first sub-step; couple/structure_loads divides by the step to the mean force.
/// Per (structure, floe) pair that touched in the step, in the order they first touched.
struct StructureContacts {
  static constexpr std::string_view kName = "structure_contacts";
  struct Entry {
    Index structure = 0;  ///< body record of the structure
    Index floe = 0;       ///< body record of the floe
    Vec3 impulse = Vec3::Zero(), angular_impulse = Vec3::Zero();  ///< [N s, N m s] (per metre of depth in 2D)
  };
  std::vector<Entry> entries;
  /// Per structure that floes touched in the step: each component of the floes' total force
  /// and moment at the sub-step where its magnitude was largest (a contact shorter than the
  /// fluid step peaks inside it; the step's mean is impulse / dt). On several ranks each rank's
  /// share of a sub-step: exact while a contact patch lies on one rank.
  struct Peak {
    Index structure = 0;
    Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
  };
  std::vector<Peak> peaks;
  long step = -1;  ///< the fluid step (Clock::step at its start) the entries belong to
  void add_peak(Index structure, const Vec3& force, const Vec3& moment) {
    Peak* p = nullptr;
    for (auto& e : peaks)
      if (e.structure == structure) p = &e;
    if (!p) p = &peaks.emplace_back(Peak{structure, Vec3::Zero(), Vec3::Zero()});
    for (int a = 0; a < 3; ++a) {
      if (std::abs(force[a]) > std::abs(p->force[a])) p->force[a] = force[a];
      if (std::abs(moment[a]) > std::abs(p->moment[a])) p->moment[a] = moment[a];
    }
  }
  void add(Index structure, Index floe, const Vec3& impulse, const Vec3& angular_impulse) {
    for (auto& e : entries)
      if (e.structure == structure && e.floe == floe) {
        e.impulse += impulse, e.angular_impulse += angular_impulse;
        return;
      }
    entries.push_back({structure, floe, impulse, angular_impulse});
  }
};

/// Each structure's load at the current step, in [[structure]] order (couple/structure_loads;
/// the structure_load observable reads it): from the water, the pressure force and moment of
/// couple/pressure_force; from the floes, the mean over the step of their contacts' reaction.
/// Moments about the structure's centre. [N, N m] (per metre of depth in 2D).
struct StructureLoadRecord {
  static constexpr std::string_view kName = "structure_load_record";
  struct Load {
    Vec3 water_force = Vec3::Zero(), water_moment = Vec3::Zero();
    Vec3 floes_force = Vec3::Zero(), floes_moment = Vec3::Zero();
    /// Per component, the floes' force and moment at the sub-step of largest magnitude.
    Vec3 floes_peak_force = Vec3::Zero(), floes_peak_moment = Vec3::Zero();
  };
  std::vector<Load> structures;
};

}  // namespace systems
