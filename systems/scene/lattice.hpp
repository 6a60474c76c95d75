// SPDX-License-Identifier: MIT
#pragma once
/// @file Lattice helpers the scene primitives share: every particle of a scene sits on one
/// lattice of spacing l0, at a box's lower corner + (index + 1/2) l0.
#include "engine/core/types.hpp"
#include "engine/scene/config.hpp"
#include "engine/scene/primitive.hpp"
#include "systems/components/particle_kind.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <string>

namespace systems::scene {

using engine::Vec3;

/// Closer than 0.99 l0 counts as overlapping (a floe and a solid, two floes, fluid and a solid).
inline constexpr double kOverlapFraction = 0.99;

/// Particles along an edge of length `extent` (at least one, else a failure at `key`).
inline long lattice_count(engine::ConfigTable& t, const char* key, double extent, double l0) {
  const long n = std::lround(extent / l0);
  if (n < 1) t.fail(key, fmt::format("extent {:.4g} m is smaller than one particle spacing ({:.4g} m)", extent, l0));
  return n;
}

/// Particles per axis of a box of edge lengths `extent` (1 along y in 2D), at least `at_least`.
inline std::array<long, 3> lattice_counts(engine::ConfigTable& t, const char* key, const Vec3& extent, double l0, int dim,
                                          long at_least = 1) {
  std::array<long, 3> n{1, 1, 1};
  for (int a = 0; a < 3; ++a)
    if (!(dim == 2 && a == 1)) n[engine::as_size(a)] = std::max(lattice_count(t, key, extent[a], l0), at_least);
  return n;
}

/// The lattice point (i, j, m) of a box whose lower corner is `lo`: lo + (index + 1/2) l0.
inline Vec3 lattice_point(const Vec3& lo, long i, long j, long m, double l0, int dim) {
  return {lo.x() + (static_cast<double>(i) + 0.5) * l0, dim == 2 ? 0.0 : lo.y() + (static_cast<double>(j) + 0.5) * l0,
          lo.z() + (static_cast<double>(m) + 0.5) * l0};
}

/// True for the outermost layer of an n[0] x n[1] x n[2] lattice (y ignored in 2D).
inline bool on_lattice_surface(long i, long j, long m, const std::array<long, 3>& n, int dim) {
  return i == 0 || i == n[0] - 1 || m == 0 || m == n[2] - 1 || (dim == 3 && (j == 0 || j == n[1] - 1));
}

/// The fastest initial velocity a fluid block or a floe may be given [m/s]: ten times a dam
/// break's front from a 100 m column, and below what makes the first step's CFL step vanish.
inline constexpr double kFastestStart = 1e3;

/// True when a solid's particle at r lies in a tank's interior: at least half a spacing inside
/// its walls (above an open top it may stand out).
inline bool in_interior(const engine::SceneLayout::Interior& k, const Vec3& r, double l0, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    const double lo = k.min[a] + 0.5 * l0 - 1e-9, hi = k.max[a] - 0.5 * l0 + 1e-9;
    if (r[a] < lo || (r[a] > hi && !(a == 2 && k.open_top))) return false;
  }
  return true;
}

/// The orientation of a body turned about x, then y, then z (fixed axes) by `degrees`.
inline Eigen::Quaterniond rotation_from_degrees(const Vec3& degrees) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(degrees.z() * M_PI / 180.0, Vec3::UnitZ()) *
                               Eigen::AngleAxisd(degrees.y() * M_PI / 180.0, Vec3::UnitY()) *
                               Eigen::AngleAxisd(degrees.x() * M_PI / 180.0, Vec3::UnitX());
  return q.normalized();
}

/// Fails at `max` unless max > min in every coordinate (y ignored in 2D).
inline void check_box(engine::ConfigTable& t, const Vec3& lo, const Vec3& hi, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (!(hi[a] > lo[a])) t.fail("max", fmt::format("must be greater than min in every coordinate (axis {})", "xyz"[a]));
  }
}

inline bool boxes_overlap(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (a1[a] <= b0[a] || b1[a] <= a0[a]) return false;
  }
  return true;
}

/// Lattice cells of a box (the resource estimate: at least one per axis, y ignored in 2D).
inline double box_cells(const Vec3& lo, const Vec3& hi, double l0, int dim) {
  double n = 1.0;
  for (int a = 0; a < 3; ++a)
    if (!(dim == 2 && a == 1)) n *= std::max(1.0, std::round((hi[a] - lo[a]) / l0));
  return n;
}

/// The obstacle of a solid whose particles span [lo, hi] (particle centres): no fluid particle
/// starts, and no floe lies, closer than 0.99 l0 to them along every axis (y ignored in 2D).
inline engine::SceneLayout::Obstacle box_obstacle(std::string what, const Vec3& lo, const Vec3& hi, double l0, int dim) {
  const Vec3 clear_lo = lo.array() - kOverlapFraction * l0, clear_hi = hi.array() + kOverlapFraction * l0;
  return {std::move(what), [clear_lo, clear_hi, dim](const Vec3& r) {
            for (int a = 0; a < 3; ++a)
              if (!(dim == 2 && a == 1) && (r[a] <= clear_lo[a] || r[a] >= clear_hi[a])) return false;
            return true;
          }};
}

/// Lays a solid block of n[0] x n[1] x n[2] lattice points from the lower corner `lo` (outer
/// layer wall, inside dummy), all of body `body` and velocity `u`, and the obstacle that keeps
/// fluid and later solids off it (`what` names it in messages): a solid box, a paddle.
inline void lay_solid_block(engine::SceneLayout& layout, const Vec3& lo, const std::array<long, 3>& n, double l0, int dim,
                            const Vec3& u, engine::Index body, std::string what) {
  Vec3 first = Vec3::Constant(1e300), last = Vec3::Constant(-1e300);
  for (long i = 0; i < n[0]; ++i)
    for (long j = 0; j < n[1]; ++j)
      for (long m = 0; m < n[2]; ++m) {
        const Vec3 r = lattice_point(lo, i, j, m, l0, dim);
        const bool surface = on_lattice_surface(i, j, m, n, dim);
        layout.solid.push_back({r, u, surface ? ParticleKind::Wall : ParticleKind::Dummy, body});
        first = first.cwiseMin(r), last = last.cwiseMax(r);
      }
  layout.obstacles.push_back(box_obstacle(std::move(what), first, last, l0, dim));
}

}  // namespace systems::scene
