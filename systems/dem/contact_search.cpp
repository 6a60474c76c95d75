// SPDX-License-Identifier: MIT
#include "systems/dem/contact_search.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/rank_records.hpp"
#include "systems/common/wall_normals.hpp"
#include "systems/components/particle_kind.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <unordered_map>

namespace systems::dem {

using engine::BodyMotion;
using systems::ParticleKind;
using engine::Vec3;

std::uint64_t cell_key(long i, long j, long k) {
  constexpr long bias = 1L << 20;
  return (static_cast<std::uint64_t>(i + bias) << 42) | (static_cast<std::uint64_t>(j + bias) << 21) |
         static_cast<std::uint64_t>(k + bias);
}

namespace {
std::array<long, 3> cell_of(const Vec3& r, double h) {
  return {static_cast<long>(std::floor(r.x() / h)), static_cast<long>(std::floor(r.y() / h)),
          static_cast<long>(std::floor(r.z() / h))};
}
}  // namespace

ContactSearch::ContactSearch(engine::SystemArgs& args) : materials_(common::Materials::read(args)), ranks_(args.scene.ranks) {
  min_impact_speed_ = args.params.get_real("min_impact_speed", 1e-3, engine::Bounds::open_closed(0.0, 10.0),
                                           "floor of the relative speed in Eq. 33 [m/s] (up to 10 m/s: the Eq. 33 "
                                           "sub-step shrinks with it)");
}

std::string ContactSearch::describe() const {
  return fmt::format("reach 1.5 l0, skin <= 0.25 l0, Eq. 33 speed floor {} m/s", min_impact_speed_);
}

void ContactSearch::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<engine::Position>()
      .read<engine::Velocity>()
      .read<engine::Kind>()
      .read<engine::BodyId>()
      .read<engine::BodyOffset>()
      .read<engine::ParticleId>()
      .read<engine::BodyStore>()
      .write<WallNormal>()
      .write<FaceFlag>()
      .write<WallArea>()
      .write<ContactSearchState>()
      .write<ContactCandidates>();
  engine::declare_communication(a, ranks_);
}

namespace {
/// The fixed walls' wall particles this process holds: a fine grid of them and a dilated coarse
/// occupancy set (they never move: indexed once, and again after each migration on ranks).
void index_fixed_walls(const engine::StepContext& ctx, ContactSearchState& s) {
  const auto& bodies = ctx.resource<engine::BodyStore>();
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  s.static_cells.clear(), s.static_coarse.clear();
  std::vector<std::pair<std::uint64_t, Index>> keyed;
  std::vector<std::array<long, 3>> coarse;  // coarse cells holding a fixed wall particle
  for (const auto& body : bodies.bodies) {
    // Fixed solids: tank and box walls, and the wall shell of a held floe (`fixed = true`),
    // which a free floe must hit like any fixed solid.
    if (body.motion != BodyMotion::Fixed) continue;
    for (Index i : body.particles) {
      const auto si = as_size(i);
      const auto k = static_cast<ParticleKind>(kind[si]);
      if (k != ParticleKind::Wall && k != ParticleKind::FloeWall) continue;
      const auto c = cell_of(pos[si], s.cell);
      keyed.emplace_back(cell_key(c[0], c[1], c[2]), i);
      coarse.push_back(cell_of(pos[si], s.coarse));
    }
  }
  // Each occupied coarse cell dilated once (a wall fills a cell with dozens of particles).
  std::sort(coarse.begin(), coarse.end());
  coarse.erase(std::unique(coarse.begin(), coarse.end()), coarse.end());
  for (const auto& cc : coarse)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) s.static_coarse.insert(cell_key(cc[0] + dx, cc[1] + dy, cc[2] + dz));
  std::sort(keyed.begin(), keyed.end());
  s.static_particles.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    s.static_particles[i] = keyed[i].second;
    auto [it, fresh] = s.static_cells.try_emplace(keyed[i].first, static_cast<Index>(i), static_cast<Index>(i + 1));
    if (!fresh) it->second.second = static_cast<Index>(i + 1);
  }
  s.layout_version = ctx.layout().layout_version();
}
}  // namespace


void ContactSearch::setup(engine::StepContext& ctx) {
  const auto& bodies = ctx.resource<engine::BodyStore>();
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  common::compute_wall_normals(bodies, pos, ctx.read<engine::BodyOffset>(), kind, ctx.scene().spacing, ctx.scene().dimension,
                       ctx.write<WallNormal>(), ctx.write<FaceFlag>(), ctx.write<WallArea>());
  auto& s = ctx.resource_mut<ContactSearchState>();
  s.materials = materials_;
  s.l0 = ctx.scene().spacing;
  s.reach = 1.5 * s.l0;
  s.cell = 2.0 * s.l0;  // reach + two skins <= 2 l0: the 27 cells around k hold every candidate
  s.coarse = 4.0 * s.l0;
  s.dimension = ctx.scene().dimension;
  s.min_impact_speed = min_impact_speed_;
  s.radius.assign(bodies.bodies.size(), 0.0);
  s.skin.assign(bodies.bodies.size(), 0.0);
  const auto offset = ctx.read<engine::BodyOffset>();
  // Each free body's radius, from the whole scene (every rank sets up on all of it).
  for (std::size_t b = 0; b < bodies.bodies.size(); ++b)
    if (bodies.bodies[b].motion == BodyMotion::Free)
      for (Index i : bodies.bodies[b].particles) s.radius[b] = std::max(s.radius[b], offset[as_size(i)].norm());
  index_fixed_walls(ctx, s);
}

bool candidates_stale(const std::vector<engine::Body>& bodies, const ContactSearchState& s, const ContactCandidates& c) {
  if (c.com_at_build.size() != bodies.size()) return true;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (bodies[b].motion == BodyMotion::Fixed) continue;
    const double turn = bodies[b].orientation.angularDistance(c.q_at_build[b]);
    if ((bodies[b].com - c.com_at_build[b]).norm() + turn * s.radius[b] > 0.5 * s.skin[b]) return true;
  }
  return false;
}

void ContactSearch::run(engine::StepContext& ctx) {
  auto& s = ctx.resource_mut<ContactSearchState>();
  auto& c = ctx.resource_mut<ContactCandidates>();
  // Like a Verlet list: the candidates stay valid while no body has moved more than half its
  // skin; a resting pile is searched once. The Eq. 33 bound is refreshed every step.
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  // On several ranks a migration renumbers the store: the candidates are carried over by id
  // (the same lists, the same skins), so the searches, and so the sub-steps, come as on one process.
  if (!candidates_stale(bodies, s, c) && layout_changed(ctx, s)) reindex(ctx, s, c);
  if (candidates_stale(bodies, s, c)) build(ctx, s, c, ctx.clock().dt);
  else plan(ctx, s, c, ctx.clock().dt);
  ctx.report("dem_candidates", static_cast<double>(c.slots.size()), engine::OverRanks::Sum);  // slots of owned particles
  ctx.report("dem_searches", static_cast<double>(c.builds), engine::OverRanks::Same);
}

namespace {

bool is_wall(std::uint8_t kind) {
  const auto k = static_cast<ParticleKind>(kind);
  return k == ParticleKind::Wall || k == ParticleKind::FloeWall;
}

/// Which free bodies are near another moving body, and which near a fixed wall (the broad
/// phase), after each moving body's skin is set for the coming `horizon` seconds.
struct NearBodies {
  std::vector<char> moving, fixed;
};
NearBodies broad_phase(const engine::StepContext& ctx, const std::vector<engine::Body>& bodies, ContactSearchState& s,
                       double horizon) {
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  const std::size_t nb = bodies.size();
  const double l0 = s.l0;
  // Per moving body: bounding box of its wall particles, its skin.
  std::vector<Vec3> lo(nb, Vec3::Constant(1e300)), hi(nb, Vec3::Constant(-1e300));
  std::vector<char> moving(nb, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& body = bodies[b];
    if (body.motion == BodyMotion::Fixed) continue;
    moving[b] = 1;
    for (Index i : body.particles) {
      const auto si = as_size(i);
      if (!is_wall(kind[si])) continue;
      lo[b] = lo[b].cwiseMin(pos[si]), hi[b] = hi[b].cwiseMax(pos[si]);
    }
    const double speed = body.motion == BodyMotion::Free ? body.velocity.norm() + body.angular_velocity.norm() * s.radius[b]
                                                        : body.prescribed_speed_bound(ctx.clock().time, horizon);
    s.skin[b] = std::min(2.0 * speed * horizon + 0.05 * l0, 0.25 * l0);
  }
  // Each pair with a free body, found through a grid of the free bodies' boxes (O(N), not a
  // test of every pair: 10,000 floes are 5e7 pairs), and free bodies vs the coarse grid of the
  // fixed walls. The grid's cell is the largest free body's padded box, so each box lies in at
  // most 2 cells per axis. The prescribed bodies (paddles, gates, moving structures: few, and
  // some span the tank) are tested against every free body instead.
  NearBodies near{std::vector<char>(nb, 0), std::vector<char>(nb, 0)};
  double max_skin = 0.0, grid_cell = 0.0;
  for (std::size_t b = 0; b < nb; ++b)
    if (moving[b]) max_skin = std::max(max_skin, s.skin[b]);
  const double grid_pad = s.reach + 2.0 * max_skin;
  for (std::size_t b = 0; b < nb; ++b)
    if (bodies[b].motion == BodyMotion::Free && lo[b].x() <= hi[b].x())
      grid_cell = std::max(grid_cell, (hi[b] - lo[b]).maxCoeff() + 2.0 * grid_pad);
  auto boxes_meet = [&](std::size_t p, std::size_t q) {
    const double pad = s.reach + s.skin[p] + s.skin[q];
    for (int a = 0; a < 3; ++a)
      if (lo[p][a] - pad > hi[q][a] || lo[q][a] > hi[p][a] + pad) return false;
    return true;
  };
  std::vector<std::pair<std::uint64_t, std::size_t>> grid;  // (cell, free body), sorted
  std::vector<std::size_t> prescribed;
  for (std::size_t b = 0; b < nb; ++b) {
    if (!moving[b] || lo[b].x() > hi[b].x()) continue;
    if (bodies[b].motion != BodyMotion::Free) {
      prescribed.push_back(b);
      continue;
    }
    const auto c0 = cell_of(lo[b], grid_cell), c1 = cell_of(hi[b], grid_cell);
    for (long i = c0[0]; i <= c1[0]; ++i)
      for (long j = c0[1]; j <= c1[1]; ++j)
        for (long k = c0[2]; k <= c1[2]; ++k) grid.emplace_back(cell_key(i, j, k), b);
  }
  std::sort(grid.begin(), grid.end());
  for (std::size_t p = 0; p < nb; ++p) {
    if (bodies[p].motion != BodyMotion::Free) continue;
    if (lo[p].x() <= hi[p].x()) {
      const auto c0 = cell_of(lo[p] - Vec3::Constant(grid_pad), grid_cell), c1 = cell_of(hi[p] + Vec3::Constant(grid_pad), grid_cell);
      for (long i = c0[0]; i <= c1[0] && !near.moving[p]; ++i)
        for (long j = c0[1]; j <= c1[1] && !near.moving[p]; ++j)
          for (long k = c0[2]; k <= c1[2] && !near.moving[p]; ++k) {
            const std::uint64_t key = cell_key(i, j, k);
            for (auto it = std::lower_bound(grid.begin(), grid.end(), std::pair<std::uint64_t, std::size_t>{key, 0});
                 it != grid.end() && it->first == key; ++it)
              if (it->second != p && boxes_meet(p, it->second)) near.moving[p] = near.moving[it->second] = 1;
          }
      for (std::size_t q : prescribed)
        if (boxes_meet(p, q)) near.moving[p] = near.moving[q] = 1;
    }
    const auto c0 = cell_of(lo[p] - Vec3::Constant(s.reach + s.skin[p]), s.coarse);
    const auto c1 = cell_of(hi[p] + Vec3::Constant(s.reach + s.skin[p]), s.coarse);
    for (long i = c0[0]; i <= c1[0] && !near.fixed[p]; ++i)
      for (long j = c0[1]; j <= c1[1] && !near.fixed[p]; ++j)
        for (long k = c0[2]; k <= c1[2] && !near.fixed[p]; ++k)
          if (s.static_coarse.count(cell_key(i, j, k))) near.fixed[p] = 1;
  }
  return near;
}

/// The candidate slots of one block of floe-wall particles.
struct BlockOut {
  std::vector<ContactCandidates::Slot> slots;
  std::vector<Index> partners;
};

/// Narrow phase: for the floe-wall particles of free bodies near something, in blocks (in
/// order, so the result does not depend on the number of threads), the wall particles of every
/// other body within reach + skin.
std::vector<BlockOut> narrow_phase(const engine::StepContext& ctx, const std::vector<engine::Body>& bodies,
                                   const ContactSearchState& s, const NearBodies& near) {
  const auto pos = ctx.read<engine::Position>();
  const auto kind = ctx.read<engine::Kind>();
  const auto bid = ctx.read<engine::BodyId>();
  const std::size_t nb = bodies.size();
  // Grid of the wall particles of the moving bodies that are near another moving body.
  std::vector<std::pair<std::uint64_t, Index>> dyn;
  for (std::size_t b = 0; b < nb; ++b) {
    if (!near.moving[b]) continue;
    for (Index i : bodies[b].particles) {
      const auto si = as_size(i);
      if (!is_wall(kind[si])) continue;
      const auto c = cell_of(pos[si], s.cell);
      dyn.emplace_back(cell_key(c[0], c[1], c[2]), i);
    }
  }
  std::sort(dyn.begin(), dyn.end());
  auto dyn_range = [&](std::uint64_t key) {
    auto first = std::lower_bound(dyn.begin(), dyn.end(), std::pair<std::uint64_t, Index>{key, -1});
    auto last = first;
    while (last != dyn.end() && last->first == key) ++last;
    return std::pair{first, last};
  };
  // The floe-wall particles this process owns (all of them on one process; ghosts are another
  // rank's slots, found there).
  const auto owned = ctx.layout().owned_range(ParticleKind::FloeWall);
  std::vector<Index> work;
  for (std::size_t b = 0; b < nb; ++b) {
    if (bodies[b].motion != BodyMotion::Free || !(near.moving[b] || near.fixed[b])) continue;
    for (Index i : bodies[b].particles)
      if (owned.contains(i)) work.push_back(i);
  }
  constexpr std::size_t kBlock = 512;
  const std::size_t nblocks = (work.size() + kBlock - 1) / kBlock;
  std::vector<BlockOut> blocks(nblocks);
  const int ylo = s.dimension == 3 ? -1 : 0, yhi = s.dimension == 3 ? 1 : 0;
  oneapi::tbb::parallel_for(std::size_t{0}, nblocks, [&](std::size_t bi) {
    auto& o = blocks[bi];
    std::vector<std::pair<Index, Index>> found;  // (body q, particle l)
    for (std::size_t w = bi * kBlock; w < std::min(work.size(), (bi + 1) * kBlock); ++w) {
      const Index k = work[w];
      const auto sk = as_size(k);
      const Index p = bid[sk];
      const auto up = as_size(p);
      const Vec3 rk = pos[sk];
      found.clear();
      const auto c = cell_of(rk, s.cell);
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = ylo; dy <= yhi; ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const auto key = cell_key(c[0] + dx, c[1] + dy, c[2] + dz);
            if (near.fixed[up]) {
              auto it = s.static_cells.find(key);
              if (it != s.static_cells.end())
                for (Index x = it->second.first; x < it->second.second; ++x) {
                  const Index l = s.static_particles[as_size(x)];
                  const double r = s.reach + s.skin[up];
                  if ((pos[as_size(l)] - rk).squaredNorm() < r * r) found.emplace_back(bid[as_size(l)], l);
                }
            }
            if (near.moving[up]) {
              auto [first, last] = dyn_range(key);
              for (auto it = first; it != last; ++it) {
                const Index l = it->second;
                const Index q = bid[as_size(l)];
                const auto uq = as_size(q);
                if (q == p || (bodies[uq].motion == BodyMotion::Free && q < p)) continue;  // floe pairs once
                const double r = s.reach + s.skin[up] + s.skin[uq];
                if ((pos[as_size(l)] - rk).squaredNorm() < r * r) found.emplace_back(q, l);
              }
            }
          }
      if (found.empty()) continue;
      std::sort(found.begin(), found.end());
      for (std::size_t a = 0; a < found.size();) {
        std::size_t e = a;
        ContactCandidates::Slot slot;
        slot.k = k, slot.body_k = p, slot.body_q = found[a].first;
        slot.first = static_cast<Index>(o.partners.size());
        while (e < found.size() && found[e].first == found[a].first) o.partners.push_back(found[e++].second);
        slot.last = static_cast<Index>(o.partners.size());
        o.slots.push_back(slot);
        a = e;
      }
    }
  });
  return blocks;
}

/// Each slot's body-pair group, in order of first appearance.
void assign_groups(ContactCandidates& out) {
  out.groups.clear();
  std::vector<std::pair<std::pair<Index, Index>, Index>> group_of;  // sorted (body pair) -> group
  for (auto& sl : out.slots) {
    const std::pair<Index, Index> bp{sl.body_k, sl.body_q};
    auto g = std::lower_bound(group_of.begin(), group_of.end(), bp, [](const auto& a, const auto& b) { return a.first < b; });
    if (g == group_of.end() || g->first != bp) {
      g = group_of.insert(g, {bp, static_cast<Index>(out.groups.size())});
      out.groups.push_back(bp);
    }
    sl.group = g->second;
  }
}

std::uint64_t slot_key(std::int64_t particle_id, Index body_q) {
  return (static_cast<std::uint64_t>(particle_id) << 32) | static_cast<std::uint32_t>(body_q);
}

/// The blocks concatenated into `out`, keeping the tangential springs of pairs that were
/// candidates before (by particle id and other body: on several ranks the springs of every
/// rank, since a particle may have moved to another), and each slot's body-pair group.
void merge_blocks(engine::StepContext& ctx, std::vector<BlockOut>& blocks, ContactCandidates& out) {
  const auto id = ctx.read<engine::ParticleId>();
  std::vector<std::pair<std::uint64_t, Vec3>> previous;
  previous.reserve(out.slots.size());
  for (std::size_t i = 0; i < out.slots.size(); ++i)
    if (out.tangential[i].squaredNorm() > 0.0) previous.emplace_back(out.keys[i], out.tangential[i]);
  if (ctx.ranks() > 1) {
    constexpr std::size_t kWidth = 5;  // the key's particle id and body (exact as doubles), the spring
    std::vector<double> mine;
    mine.reserve(previous.size() * kWidth);
    for (const auto& [key, t] : previous)
      mine.insert(mine.end(), {static_cast<double>(key >> 32), static_cast<double>(key & 0xffffffffu), t.x(), t.y(), t.z()});
    const auto all = ctx.all_gather(mine);
    previous.clear();
    for (std::size_t r = 0; r + kWidth <= all.size(); r += kWidth)
      previous.emplace_back(slot_key(static_cast<std::int64_t>(all[r]), static_cast<Index>(all[r + 1])),
                            Vec3(all[r + 2], all[r + 3], all[r + 4]));
  }
  std::sort(previous.begin(), previous.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  out.slots.clear(), out.partners.clear(), out.keys.clear(), out.tangential.clear(), out.groups.clear();
  for (auto& b : blocks) {
    const auto shift = static_cast<Index>(out.partners.size());
    for (auto sl : b.slots) {
      sl.first += shift, sl.last += shift;
      out.slots.push_back(sl);
    }
    out.partners.insert(out.partners.end(), b.partners.begin(), b.partners.end());
  }
  for (auto& sl : out.slots) {
    const std::uint64_t key = slot_key(id[as_size(sl.k)], sl.body_q);
    out.keys.push_back(key);
    auto it = std::lower_bound(previous.begin(), previous.end(), key, [](const auto& a, std::uint64_t k) { return a.first < k; });
    out.tangential.push_back(it != previous.end() && it->first == key ? it->second : Vec3::Zero());
  }
  // On several ranks the partners' ids too: a migration renumbers the store (reindex()).
  out.partner_ids.clear();
  if (ctx.ranks() > 1)
    for (Index l : out.partners) out.partner_ids.push_back(id[as_size(l)]);
  assign_groups(out);
}

}  // namespace

void ContactSearch::reindex(engine::StepContext& ctx, ContactSearchState& s, ContactCandidates& c) {
  index_fixed_walls(ctx, s);
  const auto id = ctx.read<engine::ParticleId>();
  const auto kind = ctx.read<engine::Kind>();
  const auto owned = ctx.layout().owned_range(ParticleKind::FloeWall);
  // id -> index, for the ids the candidates name (k and partners: a few per contact slot), found
  // by a scan of the wall particles held here.
  std::unordered_map<std::int32_t, Index> where;
  auto resolve = [&](std::vector<std::int32_t> needed) {
    std::sort(needed.begin(), needed.end());
    needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
    if (needed.empty()) return;
    for (Index i = 0; i < static_cast<Index>(id.size()); ++i)
      if (is_wall(kind[as_size(i)]) && std::binary_search(needed.begin(), needed.end(), id[as_size(i)]))
        where.emplace(id[as_size(i)], i);
  };
  std::vector<std::int32_t> named(c.partner_ids.begin(), c.partner_ids.end());
  for (auto key : c.keys) named.push_back(static_cast<std::int32_t>(key >> 32));
  resolve(std::move(named));
  // Slots whose particle k is still owned here keep their place; the others go to k's new owner:
  // (k id, body k, body q, partners, spring, partner ids...).
  ContactCandidates kept;
  std::vector<double> leaving;
  bool lost = false;
  auto add = [&](std::int32_t k_id, Index body_k, Index body_q, std::span<const std::int32_t> partner_ids, const Vec3& spring) {
    ContactCandidates::Slot sl;
    sl.k = where.at(k_id), sl.body_k = body_k, sl.body_q = body_q;
    sl.first = static_cast<Index>(kept.partners.size());
    for (std::int32_t pid : partner_ids) {
      const auto it = where.find(pid);
      if (it == where.end()) {
        lost = true;  // cannot happen while the halo covers the contact reach; then search again
        continue;
      }
      kept.partners.push_back(it->second), kept.partner_ids.push_back(pid);
    }
    sl.last = static_cast<Index>(kept.partners.size());
    kept.slots.push_back(sl), kept.keys.push_back(slot_key(k_id, body_q)), kept.tangential.push_back(spring);
  };
  for (std::size_t i = 0; i < c.slots.size(); ++i) {
    const auto& sl = c.slots[i];
    const auto k_id = static_cast<std::int32_t>(c.keys[i] >> 32);
    const std::span<const std::int32_t> pids(c.partner_ids.data() + sl.first, as_size(sl.last - sl.first));
    const auto it = where.find(k_id);
    if (it != where.end() && owned.contains(it->second)) {
      add(k_id, sl.body_k, sl.body_q, pids, c.tangential[i]);
      continue;
    }
    leaving.insert(leaving.end(), {static_cast<double>(k_id), static_cast<double>(sl.body_k), static_cast<double>(sl.body_q),
                                   static_cast<double>(pids.size()), c.tangential[i].x(), c.tangential[i].y(), c.tangential[i].z()});
    for (std::int32_t pid : pids) leaving.push_back(static_cast<double>(pid));
  }
  const auto arriving = ctx.all_gather(leaving);
  named.clear();
  for (std::size_t r = 0; r < arriving.size(); r += 7 + static_cast<std::size_t>(arriving[r + 3])) {
    named.push_back(static_cast<std::int32_t>(arriving[r]));
    for (std::size_t x = 0; x < static_cast<std::size_t>(arriving[r + 3]); ++x) named.push_back(static_cast<std::int32_t>(arriving[r + 7 + x]));
  }
  resolve(std::move(named));
  std::vector<std::int32_t> pids;
  for (std::size_t r = 0; r < arriving.size();) {
    const auto k_id = static_cast<std::int32_t>(arriving[r]);
    const auto n = static_cast<std::size_t>(arriving[r + 3]);
    pids.clear();
    for (std::size_t x = 0; x < n; ++x) pids.push_back(static_cast<std::int32_t>(arriving[r + 7 + x]));
    const auto it = where.find(k_id);
    if (it != where.end() && owned.contains(it->second))
      add(k_id, static_cast<Index>(arriving[r + 1]), static_cast<Index>(arriving[r + 2]), pids,
          Vec3(arriving[r + 4], arriving[r + 5], arriving[r + 6]));
    r += 7 + n;
  }
  c.slots = std::move(kept.slots), c.partners = std::move(kept.partners), c.partner_ids = std::move(kept.partner_ids);
  c.keys = std::move(kept.keys), c.tangential = std::move(kept.tangential);
  assign_groups(c);
  if (ctx.all_max(lost ? 1.0 : 0.0) > 0.0) c.com_at_build.clear();  // stale everywhere: the next test searches again
}

void ContactSearch::build(engine::StepContext& ctx, ContactSearchState& s, ContactCandidates& out, double horizon) {
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  if (layout_changed(ctx, s)) index_fixed_walls(ctx, s);  // renumbered by a migration
  const NearBodies near = broad_phase(ctx, bodies, s, horizon);
  auto blocks = narrow_phase(ctx, bodies, s, near);
  merge_blocks(ctx, blocks, out);
  out.com_at_build.resize(bodies.size()), out.q_at_build.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) out.com_at_build[b] = bodies[b].com, out.q_at_build[b] = bodies[b].orientation;
  ++out.builds;
  plan(ctx, s, out, horizon);
}

void ContactSearch::plan(engine::StepContext& ctx, const ContactSearchState& s, ContactCandidates& out, double horizon) {
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  const auto pos = ctx.read<engine::Position>();
  const auto vel = ctx.read<engine::Velocity>();
  const double l0 = s.l0;
  // Which slots can touch within the horizon: gap (as dem/contact_force measures it) minus l0
  // under twice the closing distance. Eq. 33 is taken over those: pairs per body pair give the
  // mass share of one pair.
  const auto normal = ctx.read<WallNormal>();
  const auto face = ctx.read<FaceFlag>();
  std::vector<Index> per_group(out.groups.size(), 0);
  std::vector<double> speed(out.groups.size(), 0.0);
  for (const auto& sl : out.slots) {
    const auto sk = as_size(sl.k);
    const auto& bk = bodies[as_size(sl.body_k)];
    const auto& bq = bodies[as_size(sl.body_q)];
    const Vec3 nk = world_normal(bk, normal[sk]);
    const engine::Mat3 ak = body_axes(bk), aq = body_axes(bq);
    bool can = false;
    double fastest = 0.0;
    for (Index x = sl.first; x < sl.last; ++x) {
      const auto l = as_size(out.partners[as_size(x)]);
      const double u = (vel[sk] - vel[l]).norm();
      const auto geo = pair_geometry(pos[sk], pos[l], face[sk] != 0, face[l] != 0, nk, world_normal(bq, normal[l]), ak, aq, l0);
      const double closing = 2.0 * u * horizon + 0.02 * l0;  // u includes the rotation
      if (geo.gap - l0 < closing) can = true;
      fastest = std::max(fastest, u);
    }
    if (!can) continue;
    ++per_group[as_size(sl.group)];
    speed[as_size(sl.group)] = std::max(speed[as_size(sl.group)], fastest);
  }
  // Per body pair: slots that can touch and the fastest of them, over all ranks (a contact
  // patch can straddle a rank boundary: its pairs are counted where their k is owned).
  constexpr std::size_t kWidth = kContactRecordWidth;  // body-pair key, slots, fastest
  std::vector<double> mine;
  mine.reserve(out.groups.size() * kWidth);
  for (std::size_t g = 0; g < out.groups.size(); ++g)
    if (per_group[g] > 0)
      mine.insert(mine.end(), {body_pair_key(out.groups[g].first, out.groups[g].second), static_cast<double>(per_group[g]), speed[g]});
  const auto merged = common::merge_over_ranks(ctx, mine, kWidth, [](std::span<double> a, std::span<const double> b) {
    a[1] += b[1], a[2] = std::max(a[2], b[2]);
  });
  out.substep_limit = 1e300;
  out.live_limit = 1e300;  // the contacts' speeds at this state are in the plan's own
  out.can_touch = 0;
  for (std::size_t r = 0; r < merged.size(); r += kWidth) {
    const auto [p, q] = body_pair_of(merged[r]);
    const auto& bp = bodies[as_size(p)];
    const auto& bq = bodies[as_size(q)];
    const bool q_free = bq.motion == BodyMotion::Free;
    const double m_kl = pair_mass_share(bp, bq, merged[r + 1], s.dimension, l0);
    const double e_kl = s.materials.pair(as_size(p), as_size(q), q_free).modulus;
    const double v = std::max(merged[r + 2], s.min_impact_speed);
    const double t_c = common::hertz_contact_time(m_kl, 0.5 * l0, e_kl, v);
    out.substep_limit = std::min(out.substep_limit, t_c / 100.0);
    out.can_touch += static_cast<long>(merged[r + 1]);
  }
}

}  // namespace systems::dem
