// SPDX-License-Identifier: MIT
#pragma once
#include "engine/store/body_store.hpp"
#include "engine/registry/registry.hpp"
#include "systems/components/dem.hpp"
#include "systems/common/material.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <unordered_map>
#include <unordered_set>

namespace systems::dem {

/// What the contact systems share for the whole run: materials, the grid of the fixed walls
/// (they never move, so it is built once), per-body sizes and the search parameters.
struct ContactSearchState {
  static constexpr std::string_view kName = "contact_search_state";
  common::Materials materials;
  double l0 = 0.0, reach = 0.0, cell = 0.0, coarse = 0.0;
  double min_impact_speed = 1e-3;  ///< speed floor of Eq. 33 [m/s]
  int dimension = 3;
  std::unordered_map<std::uint64_t, std::pair<Index, Index>> static_cells;  ///< cell -> range in static_particles
  std::vector<Index> static_particles;
  std::unordered_set<std::uint64_t> static_coarse;  ///< coarse cells within reach of a fixed wall particle
  std::vector<double> radius;                       ///< per body: largest |offset| of a wall particle [m]
  std::vector<double> skin;                         ///< per body, of the last build [m]
  std::uint64_t layout_version = 0;                 ///< of the store when static_particles were indexed
  // The rest is made by setup() from the scene; the skins change with each search.
  void save(engine::StateSection& out) const { out.put_vector("skin", skin); }
  void load(const engine::StateSection& in) { in.get_vector("skin", skin); }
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
  /// On several ranks, after a migration renumbered the store: the same candidate lists at the
  /// new indices (by particle id), each slot on the rank that now owns its particle k
  /// (collective). The build's reference state and skins are kept, so the next search comes
  /// when it would on one process.
  static void reindex(engine::StepContext& ctx, ContactSearchState& state, ContactCandidates& c);
  /// On several ranks: true when the store was renumbered (a migration) since the fixed walls
  /// were indexed, so every particle index the candidates hold is stale.
  static bool layout_changed(const engine::StepContext& ctx, const ContactSearchState& state) {
    return ctx.ranks() > 1 && ctx.layout().layout_version() != state.layout_version;
  }
  /// The contact systems on several ranks: each rank takes the slots of the floe-wall particles
  /// it owns, their partners among its owned particles and ghosts (the halo, 1.5 (r_e + skin) = 3.75 l0,
  /// covers the contact reach of 1.5 l0 + skins); the Eq. 33 bound and the pairs per body pair
  /// are combined over the ranks, and a slot's tangential spring follows its particle (keyed by
  /// particle id) when the particle moves to another rank.
  bool runs_on_ranks() const override { return true; }

 private:
  common::Materials materials_;
  int ranks_ = 1;
  double min_impact_speed_;
};

/// Distance of a pair k-l and the contact normal (unit, pointing from the body of l towards
/// k, the direction of the force on k). Each wall particle stands for a piece of its solid's
/// surface (paper §4.2 rules after Eq. 19):
///   (1) l is a face particle: the square tile of side l0 it covers on its face (normal n_l,
///       edges along the body axes R_l); distance from r_k to the tile;
///   (2) else k is a face particle: distance from r_l to k's own tile (normal -n_k on k);
///   (3) else: two spheres, |r_k - r_l|.
/// Inside a face the tiles make a flat plane: the distance is the height above it and the
/// normal the face normal (exactly the paper's rules 1-2), so a floe slides without bumps;
/// past the last tile the distance grows smoothly around the tile's edge. Each rule is a
/// continuous function of the positions, and the contact partner is the candidate at the
/// smallest distance, so the overlap l0 - d never jumps when the partner changes (a jump
/// injects elastic energy; see dem/contact_force.hpp). A particle behind the tile's plane
/// (through the wall layer) gets d = 0, an overlap of l0: a penetration failure.
struct PairGeometry {
  Vec3 normal;
  double gap;
};
inline PairGeometry tile_distance(const Vec3& point, const Vec3& centre, const Vec3& n, const engine::Mat3& axes, double l0) {
  const Vec3 w = point - centre;
  const double height = w.dot(n);
  if (height <= 0.0) return {n, 0.0};
  Vec3 v = height * n;
  for (int a = 0; a < 3; ++a) {
    const double along = w.dot(axes.col(a));
    const double excess = std::abs(along) - 0.5 * l0;
    if (excess > 0.0 && std::abs(axes.col(a).dot(n)) < 0.5) v += std::copysign(excess, along) * axes.col(a);
  }
  const double d = v.norm();
  return {v / d, d};
}
inline PairGeometry pair_geometry(const Vec3& rk, const Vec3& rl, bool k_face, bool l_face, const Vec3& n_k, const Vec3& n_l,
                                  const engine::Mat3& axes_k, const engine::Mat3& axes_l, double l0) {
  if (l_face) return tile_distance(rk, rl, n_l, axes_l, l0);
  if (k_face) {
    const PairGeometry g = tile_distance(rl, rk, n_k, axes_k, l0);
    return {-g.normal, g.gap};
  }
  const Vec3 rkl = rk - rl;
  const double d = rkl.norm();
  return {rkl / d, d};
}

/// World-frame wall normal of a particle of body b (tanks and boxes never turn: identity; a
/// flap paddle's orientation is its turn from rest).
inline Vec3 world_normal(const engine::Body& b, const Vec3& n) { return b.orientation * n; }
/// Axes of a body's lattice in the world.
inline engine::Mat3 body_axes(const engine::Body& b) { return b.orientation.toRotationMatrix(); }

/// True when a moving body has travelled more than half its skin since the candidates were built.
bool candidates_stale(const std::vector<engine::Body>& bodies, const ContactSearchState& s, const ContactCandidates& c);

/// Runs f(i) for i in [0, n): serially for short loops (a contact patch of a few hundred pairs
/// costs less than waking the other thread), in parallel blocks otherwise.
template <class F>
void for_each_slot(std::size_t n, F&& f);

/// A body pair (p, q) as one exact double (the key of the records combined over ranks).
inline double body_pair_key(Index p, Index q) { return static_cast<double>(p) * 67108864.0 + static_cast<double>(q); }
inline std::pair<Index, Index> body_pair_of(double key) {
  const auto k = static_cast<std::int64_t>(key);
  return {static_cast<Index>(k / 67108864), static_cast<Index>(k % 67108864)};
}
/// Width of a contact record combined over ranks: body-pair key, pairs in contact (or that can
/// touch), the fastest |u_k - u_l| among them.
inline constexpr std::size_t kContactRecordWidth = 3;

/// m_kl of Eq. 20 for one of the n_pairs particle pairs in contact between bodies p (free) and q:
/// the reduced mass m* = m_p m_q / (m_p + m_q) (m_p against a fixed or forced q) shared among the
/// pairs, times the slice depth in 2D (pair_depth) [kg].
inline double pair_mass_share(const engine::Body& p, const engine::Body& q, double n_pairs, int dimension, double l0) {
  const double reduced = q.motion == engine::BodyMotion::Free ? p.mass * q.mass / (p.mass + q.mass) : p.mass;
  return reduced * common::pair_depth(dimension, l0) / n_pairs;
}

/// Packs integer cell coordinates into one key.
std::uint64_t cell_key(long i, long j, long k);

template <class F>
void for_each_slot(std::size_t n, F&& f) {
  constexpr std::size_t kSerialBelow = 2048, kGrain = 512;
  if (n < kSerialBelow) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

}  // namespace systems::dem
