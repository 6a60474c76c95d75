// SPDX-License-Identifier: MIT
#include "systems/neighbour/cell_list.hpp"

#include "engine/core/error.hpp"
#include "engine/store/core_components.hpp"

#include <fmt/format.h>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>

#include <cmath>

namespace systems::neighbour {

using engine::ParticleKind;

CellList::CellList(engine::SystemArgs& a) : dim_(a.scene.dimension) {
  auto mps = a.root.table("mps", "parameters shared by the MPS systems (paper Table 4)");
  const double re = mps.get_real("effective_radius", 2.1, engine::Bounds::closed(1.5, 4.0), "r_e / l0");
  const double radius = a.params.get_real("radius", re, engine::Bounds::positive(),
                                          "interaction radius in units of l0 (default: [mps] effective_radius)");
  skin_ = a.params.get_real("skin", 0.4, engine::Bounds::non_negative(), "Verlet skin in units of l0") * a.scene.spacing;
  sort_every_ = a.params.get_int("sort_every", 8, engine::Bounds::closed(0, 1e9),
                                 "reorder fluid particles by cell every N list builds (0: never)");
  cutoff_ = radius * a.scene.spacing + skin_;
  reach_ = a.params.get_int("cells_per_cutoff", 2, engine::Bounds::closed(1, 3),
                            "cells across one cutoff (cells of cutoff / k, a (2k + 1)^d stencil)");
  cell_ = cutoff_ / static_cast<double>(reach_);
  gravity_ = a.scene.gravity.norm();
  l0_ = a.scene.spacing;
  park_ = a.params.get_choice("escaped_fluid", "stop", {"stop", "park"},
                              "a fluid particle leaving [domain]: stop the run (numerical failure) or park it at rest "
                              "below the domain's contents, out of the flow, and count it (fluid_parked)") == "park";
  origin_ = a.scene.domain_min - Vec3::Constant(reach_ * cell_);
  for (int d = 0; d < 3; ++d)
    n_[d] = (dim_ == 2 && d == 1) ? 1
                                   : static_cast<long>(std::ceil((a.scene.domain_max[d] - origin_[d]) / cell_)) + 2 * reach_;
  if (dim_ == 2) origin_.y() = -0.5 * cell_;
  if (static_cast<double>(n_[0]) * static_cast<double>(n_[1]) * static_cast<double>(n_[2]) > 2e9)
    a.params.fail("radius", "the domain holds more than 2e9 cells at this spacing; shrink [domain]");
}

std::string CellList::describe() const {
  return fmt::format("cutoff {:.4g} m (skin {:.3g} m), {} x {} x {} cells", cutoff_, skin_, n_[0], n_[1], n_[2]);
}

void CellList::setup(engine::StepContext& ctx) {
  if (!park_) return;
  // Spots one cutoff apart (rows in 2D, layers in 3D) from half a spacing above the domain's
  // floor, all more than a cutoff below every particle, so parked ones stay out of every list.
  const auto pos = ctx.read<engine::Position>();
  double lowest = 1e300;
  for (const auto& p : pos) lowest = std::min(lowest, p.z());
  const Vec3 lo = ctx.scene().domain_min, hi = ctx.scene().domain_max;
  const double z = lo.z() + 0.5 * l0_, pitch = 1.05 * cutoff_;
  if (lowest - z <= pitch)
    throw engine::SceneError(fmt::format(
        "[system.\"neighbour/cell_list\"] escaped_fluid = \"park\" needs room below the lowest particle (z = {:.4g} m) "
        "for the parked fluid: lower [domain] min z to at most {:.4g} m",
        lowest, lowest - pitch - 0.5 * l0_));
  // Layers of spots from the floor up, as many as fit more than a cutoff below the lowest one.
  for (double zl = z; lowest - zl > pitch; zl += pitch)
    for (double y = dim_ == 2 ? 0.0 : lo.y() + 0.5 * l0_; y <= (dim_ == 2 ? 0.0 : hi.y() - 0.5 * l0_); y += pitch) {
      for (double x = lo.x() + 0.5 * l0_; x <= hi.x() - 0.5 * l0_; x += pitch) spots_.emplace_back(x, y, zl);
      if (dim_ == 2) break;
    }
}

bool CellList::park_escaped(engine::StepContext& ctx) {
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  const auto id = ctx.read<engine::ParticleId>();
  const auto fluid = ctx.range(ParticleKind::Fluid);
  const Vec3 lo = ctx.scene().domain_min, hi = ctx.scene().domain_max;
  bool moved = false;
  for (Index i = fluid.begin; i < fluid.end; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Vec3& p = pos[si];
    if (!p.allFinite()) continue;  // stays a numerical failure
    bool inside = true;
    for (int d = 0; d < 3 && inside; ++d)
      if (!(dim_ == 2 && d == 1)) inside = p[d] >= lo[d] && p[d] <= hi[d];
    if (inside) continue;
    std::size_t spot = parked_.size();
    for (const auto& [pid, s] : parked_)
      if (pid == id[si]) spot = s;
    if (spot == parked_.size()) {
      if (spot >= spots_.size())
        ctx.fail("fluid particle {} left the domain at ({:.5g}, {:.5g}, {:.5g}) m and all {} parking spots are taken", id[si], p.x(),
                 p.y(), p.z(), spots_.size());
      parked_.emplace_back(id[si], spot);
      if (parked_.size() <= 5)
        fmt::print(stderr, "floe: t = {:.4f} s: fluid particle {} left the domain at ({:.4g}, {:.4g}, {:.4g}) m; parked{}\n",
                   ctx.clock().time, id[si], p.x(), p.y(), p.z(), parked_.size() == 5 ? " (further ones: fluid_parked)" : "");
    }
    pos[si] = spots_[spot];
    vel[si].setZero();
    moved = true;
  }
  return moved;
}

void CellList::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .write<engine::Velocity>()  // only to park escaped fluid at rest
      .read<engine::ParticleId>()
      .write<engine::Position>()  // reordered with every column when sorting
      .write<engine::Structural>()
      .write<PositionAtNeighbourBuild>()
      .write<NeighbourList>();
}

void CellList::bin(engine::StepContext& ctx) {
  const auto pos = ctx.read<engine::Position>();
  const std::size_t n = pos.size();
  particle_cell_.resize(n);
  const Vec3 lo = ctx.scene().domain_min, hi = ctx.scene().domain_max;
  // Cell of every particle, and the domain check.
  const long bad = oneapi::tbb::parallel_reduce(
      oneapi::tbb::blocked_range<std::size_t>(0, n, 4096), -1L,
      [&](const auto& r, long found) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Vec3& p = pos[i];
          bool inside = p.allFinite();
          for (int d = 0; d < 3 && inside; ++d)
            if (!(dim_ == 2 && d == 1)) inside = p[d] >= lo[d] && p[d] <= hi[d];
          if (!inside) {
            if (found < 0) found = static_cast<long>(i);
            particle_cell_[i] = 0;
            continue;
          }
          const long cx = static_cast<long>((p.x() - origin_.x()) / cell_);
          const long cy = dim_ == 2 ? 0 : static_cast<long>((p.y() - origin_.y()) / cell_);
          const long cz = static_cast<long>((p.z() - origin_.z()) / cell_);
          particle_cell_[i] = static_cast<Index>((cz * n_[1] + cy) * n_[0] + cx);
        }
        return found;
      },
      [](long a, long b) { return a < 0 ? b : (b < 0 ? a : std::min(a, b)); });
  if (bad >= 0 && park_ && park_escaped(ctx)) {
    bin(ctx);  // again, with the parked particles on their spots
    return;
  }
  if (bad >= 0) {
    const auto id = ctx.read<engine::ParticleId>()[static_cast<std::size_t>(bad)];
    const Vec3& p = pos[static_cast<std::size_t>(bad)];
    ctx.fail("particle {} ({}) left the domain or is not finite: position ({:.5g}, {:.5g}, {:.5g}) m", id,
             engine::to_string(ctx.layout().kind_of(static_cast<Index>(bad))), p.x(), p.y(), p.z());
  }
  // Counting sort of particles by cell (serial and stable: deterministic for any thread count).
  const std::size_t ncell = static_cast<std::size_t>(n_[0] * n_[1] * n_[2]);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(particle_cell_[i]) + 1];
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_particles_[cursor_[static_cast<std::size_t>(particle_cell_[i])]++] = static_cast<Index>(i);
}

void CellList::build(engine::StepContext& ctx) {
  auto& list = ctx.resource_mut<NeighbourList>();
  const auto fluid = ctx.range(ParticleKind::Fluid);
  // Reorder the fluid by cell now and then, before binning the final order.
  if (sort_every_ > 0 && list.builds % sort_every_ == 0 && fluid.size() > 1) {
    bin(ctx);
    std::vector<Index> order;
    order.reserve(static_cast<std::size_t>(fluid.size()));
    for (Index p : cell_particles_)
      if (fluid.contains(p)) order.push_back(p - fluid.begin);
    ctx.permute(static_cast<std::size_t>(fluid.begin), order);
    ++list.sorts;
  }
  bin(ctx);
  const auto pos = ctx.read<engine::Position>();
  const std::size_t n = pos.size();
  const auto walls = ctx.range(ParticleKind::Wall);
  const auto floe_rows = ctx.range(ParticleKind::FloeWall);
  const long ny = n_[1], nx = n_[0];
  const long dy = dim_ == 2 ? 0 : reach_;
  // A wall particle needs a row only when fluid is within reach: dry walls stay on the free
  // surface (P = 0) until fluid comes closer than the cutoff, which cannot happen before the
  // next build (the list is rebuilt before anything moves skin/2). Cells holding fluid mark it.
  wet_cell_.assign(cell_start_.size() - 1, 0);
  for (Index i = fluid.begin; i < fluid.end; ++i) wet_cell_[static_cast<std::size_t>(particle_cell_[static_cast<std::size_t>(i)])] = 1;
  auto near_fluid = [&](std::size_t i) {
    const long c = particle_cell_[i];
    const long cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    for (long z = cz - reach_; z <= cz + reach_; ++z)
      for (long y = cy - dy; y <= cy + dy; ++y)
        for (long x = cx - reach_; x <= cx + reach_; ++x)
          if (wet_cell_[static_cast<std::size_t>((z * ny + y) * nx + x)]) return true;
    return false;
  };
  auto has_row = [&](std::size_t i) {
    const auto ii = static_cast<Index>(i);
    return fluid.contains(ii) || floe_rows.contains(ii) || (walls.contains(ii) && near_fluid(i));
  };
  const double cut2 = cutoff_ * cutoff_;
  // Positions copied in cell order: the candidate loop then streams through memory. The cells
  // x-1 .. x+1 of one (y, z) row are adjacent in that order, so each row is one span.
  cell_pos_.resize(n);
  oneapi::tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) { cell_pos_[k] = pos[static_cast<std::size_t>(cell_particles_[k])]; });
  auto for_each_neighbour = [&](std::size_t i, auto&& f) {
    const long c = particle_cell_[i];
    const long cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const Vec3 pi = pos[i];
    for (long z = cz - reach_; z <= cz + reach_; ++z)
      for (long y = cy - dy; y <= cy + dy; ++y) {
        const std::size_t first = static_cast<std::size_t>((z * ny + y) * nx + cx - reach_);
        const std::size_t end = cell_start_[first + static_cast<std::size_t>(2 * reach_ + 1)];
        for (std::size_t k = cell_start_[first]; k < end; ++k) {
          if ((cell_pos_[k] - pi).squaredNorm() >= cut2) continue;
          const Index j = cell_particles_[k];
          if (static_cast<std::size_t>(j) != i) f(j);
        }
      }
  };
  // One distance pass: each fixed chunk of rows fills its own buffer (kept between builds), then
  // the chunks are copied into the compressed rows. Fixed chunks keep the order deterministic.
  counts_.resize(n);
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  chunk_lists_.resize(chunks);
  oneapi::tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    auto& buf = chunk_lists_[c];
    buf.clear();
    for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const std::size_t before = buf.size();
      if (has_row(i)) for_each_neighbour(i, [&](Index j) { buf.push_back(j); });
      counts_[i] = static_cast<Index>(buf.size() - before);
    }
  });
  list.offsets.resize(n + 1);
  list.offsets[0] = 0;
  for (std::size_t i = 0; i < n; ++i) list.offsets[i + 1] = list.offsets[i] + static_cast<std::size_t>(counts_[i]);
  list.index.resize(list.offsets[n]);
  oneapi::tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    const auto& buf = chunk_lists_[c];
    std::copy(buf.begin(), buf.end(), list.index.begin() + static_cast<std::ptrdiff_t>(list.offsets[c * kChunk]));
  });
  auto ref = ctx.write<PositionAtNeighbourBuild>();
  std::copy(pos.begin(), pos.end(), ref.begin());
  list.cutoff = cutoff_;
  list.skin = skin_;
  ++list.builds;
}

void CellList::run(engine::StepContext& ctx) {
  const auto& list = ctx.resource<NeighbourList>();
  bool rebuild = list.builds == 0 || list.offsets.size() != ctx.layout().size() + 1;
  if (!rebuild) {
    const auto pos = ctx.read<engine::Position>();
    const auto ref = ctx.read<PositionAtNeighbourBuild>();
    const auto vel = ctx.read<engine::Velocity>();
    struct Max {
      double disp2 = 0.0, speed2 = 0.0;
    };
    const Max m = oneapi::tbb::parallel_reduce(
        oneapi::tbb::blocked_range<std::size_t>(0, pos.size(), 4096), Max{},
        [&](const auto& r, Max acc) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            acc.disp2 = std::max(acc.disp2, (pos[i] - ref[i]).squaredNorm());
            acc.speed2 = std::max(acc.speed2, vel[i].squaredNorm());
          }
          return acc;
        },
        [](Max a, Max b) { return Max{std::max(a.disp2, b.disp2), std::max(a.speed2, b.speed2)}; });
    const double dt = ctx.clock().dt;
    const double margin = 1.5 * dt * (std::sqrt(m.speed2) + gravity_ * dt);
    rebuild = std::sqrt(m.disp2) + margin > 0.5 * skin_;
  }
  if (rebuild) build(ctx);
  ctx.report("neighbour_builds", static_cast<double>(ctx.resource<NeighbourList>().builds));
  if (park_) ctx.report("fluid_parked", static_cast<double>(parked_.size()));
}

}  // namespace systems::neighbour
