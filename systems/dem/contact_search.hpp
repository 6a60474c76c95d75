// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/body_store.hpp"
#include "engine/system/registry.hpp"
#include "systems/components/dem.hpp"
#include "systems/dem/material.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <unordered_map>
#include <unordered_set>

namespace systems::dem {

/// What the contact systems share for the whole run: materials, the grid of the fixed walls
/// (they never move, so it is built once), per-body sizes and the search parameters.
struct ContactSearchState {
  static constexpr std::string_view kName = "contact_search_state";
  Materials materials;
  double l0 = 0.0, reach = 0.0, cell = 0.0, coarse = 0.0;
  double min_impact_speed = 1e-3;  ///< speed floor of Eq. 33 [m/s]
  int dimension = 3;
  std::unordered_map<std::uint64_t, std::pair<Index, Index>> static_cells;  ///< cell -> range in static_particles
  std::vector<Index> static_particles;
  std::unordered_set<std::uint64_t> static_coarse;  ///< coarse cells within reach of a fixed wall particle
  std::vector<double> radius;                       ///< per body: largest |offset| of a wall particle [m]
  std::vector<double> skin;                         ///< per body, of the last build [m]
};

/// The broad and narrow phase of the rigid-body contact (paper §4.2): for each floe-wall
/// particle k, the wall particles of every other body q within reach + skin, so that over the
/// coming fluid step the closest particle l of q (the contact partner of Eq. 19) is among them.
///   reach = 1.5 l0: a face contact (rules 1-2) needs a gap under l0 with k at most l0 to the
///           side of l, i.e. |r_kl| < sqrt(2) l0; rule 3 needs |r_kl| < l0.
///   skin_p = min(2 s_p dt_f + 0.05 l0, 0.25 l0), s_p = |v_p| + |w_p| R_p: twice the distance a
///           particle of body p can travel in the step; dem/contact_force searches again if a
///           body has moved more than half its skin.
/// Broad phase: bounding boxes of the moving bodies against each other, and a coarse occupancy
/// grid of the fixed walls; a floe near nothing costs one box test. Floe-floe pairs are kept
/// once (k in the lower body index), floe-wall pairs from the floe's side.
/// It also evaluates Eq. (33) for the candidates, the sub-step limit
///   dt_s <= min t_c / 100,  t_c = 2.87 (m_kl^2 / (l_kl E_kl^2 |u_k - u_l|))^(1/5),
/// with m_kl the pair's share of the bodies' reduced mass (see dem/contact_force.hpp),
/// l_kl = l0/2 (Eq. 20) and |u_k - u_l| floored at `min_impact_speed` (a resting contact would
/// otherwise allow any step). Units: SI.
class ContactSearch final : public engine::SystemBase<ContactSearch> {
 public:
  static constexpr std::string_view kName = "dem/contact_search";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit ContactSearch(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;

  /// Rebuilds `out` for the motion over the next `horizon` seconds (shared with contact_force).
  static void build(engine::StepContext& ctx, ContactSearchState& state, ContactCandidates& out, double horizon);
  /// Marks the slots that can touch within `horizon` and evaluates Eq. 33 for them.
  static void plan(engine::StepContext& ctx, const ContactSearchState& state, ContactCandidates& out, double horizon);

 private:
  Materials materials_;
  double min_impact_speed_;
};

/// Contact normal (from the body of l towards k) and gap of a pair k-l by the paper's three
/// rules (see dem/contact_force.hpp); n_k, n_l are the world-frame wall normals.
struct PairGeometry {
  Vec3 normal;
  double gap;
};
inline PairGeometry pair_geometry(const Vec3& rk, const Vec3& rl, bool k_face, bool l_face, const Vec3& n_k, const Vec3& n_l,
                                  double l0) {
  const Vec3 rkl = rk - rl;
  if (l_face || k_face) {
    const Vec3 n = l_face ? n_l : Vec3(-n_k);
    const double gap = rkl.dot(n);
    if (gap > 0.0 && (rkl - gap * n).squaredNorm() <= l0 * l0) return {n, gap};  // else: off the face
  }
  const double d = rkl.norm();
  return {rkl / d, d};
}

/// World-frame wall normal of particle i.
inline Vec3 world_normal(const engine::Body& b, const Vec3& n) {
  return b.motion == engine::BodyMotion::Free ? Vec3(b.orientation * n) : n;
}

/// True when a moving body has travelled more than half its skin since the candidates were built.
bool candidates_stale(const std::vector<engine::Body>& bodies, const ContactSearchState& s, const ContactCandidates& c);

/// Runs f(i) for i in [0, n): serially for short loops (a contact patch of a few hundred pairs
/// costs less than waking the other thread), in parallel blocks otherwise.
template <class F>
void for_each_slot(std::size_t n, F&& f);

/// Packs integer cell coordinates into one key.
std::uint64_t cell_key(long i, long j, long k);

template <class F>
void for_each_slot(std::size_t n, F&& f) {
  constexpr std::size_t kSerialBelow = 4096, kGrain = 1024;
  if (n < kSerialBelow) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

}  // namespace systems::dem
