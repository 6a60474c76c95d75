// SPDX-License-Identifier: MIT
#include "systems/shapes/cuboid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace systems::shapes {

using engine::Vec3;

Cuboid::Cuboid(scene::FloeShapeArgs& a) {
  const int dim = a.scene.dimension;
  const double l0 = a.scene.spacing;
  size_ = a.table.require_vector("size", dim, "edge lengths in the floe's frame [m] (shape = \"cuboid\")");
  for (int k = 0; k < 3; ++k) {
    if (dim == 2 && k == 1) continue;
    if (!(size_[k] > 0.0)) a.table.fail("size", "every edge must be positive");
    // A floe needs a shell around inner particles in every direction: 3 particles across.
    if (const long across = std::lround(size_[k] / l0); across < 3)
      a.table.fail("size", fmt::format("{:.4g} m along {} is {} particle(s) across at l0 = {} m; a floe needs at least 3 "
                                       "(a wall shell around inner particles): a larger size or a smaller spacing",
                                       size_[k], "xyz"[k], across, l0));
  }
}

std::array<long, 3> Cuboid::counts(double l0, int dim) const {
  std::array<long, 3> n{1, 1, 1};
  for (int k = 0; k < 3; ++k)
    if (!(dim == 2 && k == 1)) n[engine::as_size(k)] = std::max(1L, std::lround(size_[k] / l0));
  return n;
}

scene::ShapeLattice Cuboid::lattice(double l0, int dim) const {
  const auto n = counts(l0, dim);
  const Vec3 corner = -0.5 * l0 * Vec3(static_cast<double>(n[0]), static_cast<double>(n[1]), static_cast<double>(n[2]));
  scene::ShapeLattice out;
  out.offset.reserve(engine::as_size(n[0] * n[1] * n[2]));
  out.shell.reserve(out.offset.capacity());
  for (long i = 0; i < n[0]; ++i)
    for (long j = 0; j < n[1]; ++j)
      for (long m = 0; m < n[2]; ++m) {
        out.offset.emplace_back(corner.x() + (static_cast<double>(i) + 0.5) * l0,
                                dim == 2 ? 0.0 : corner.y() + (static_cast<double>(j) + 0.5) * l0,
                                corner.z() + (static_cast<double>(m) + 0.5) * l0);
        const bool shell = i == 0 || i == n[0] - 1 || m == 0 || m == n[2] - 1 || (dim == 3 && (j == 0 || j == n[1] - 1));
        out.shell.push_back(shell ? 1 : 0);
      }
  return out;
}

double Cuboid::particle_count(double l0, int dim) const {
  const auto n = counts(l0, dim);
  return static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]);
}

double Cuboid::largest_face_particles(double l0, int dim) const {
  const auto c = counts(l0, dim);
  std::array<double, 3> n{static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
  std::sort(n.begin(), n.end());
  return dim == 3 ? n[1] * n[2] : n[2];  // in 2D the sorted counts are {1, a, b}
}

Vec3 Cuboid::extent(double l0, int dim) const {
  const auto n = counts(l0, dim);
  return {static_cast<double>(n[0]) * l0, dim == 2 ? 0.0 : static_cast<double>(n[1]) * l0, static_cast<double>(n[2]) * l0};
}

bool Cuboid::near(const Vec3& local, double margin, double l0, int dim) const {
  const auto n = counts(l0, dim);
  for (int k = 0; k < 3; ++k) {
    if (dim == 2 && k == 1) continue;
    const double half = 0.5 * static_cast<double>(n[engine::as_size(k)] - 1) * l0 + margin;
    if (!(std::abs(local[k]) < half)) return false;
  }
  return true;
}

std::unique_ptr<scene::FloeShape> Cuboid::with_particles_along(int axis, long n, double l0) const {
  auto c = std::unique_ptr<Cuboid>(new Cuboid());
  c->size_ = size_;
  c->size_[axis] = static_cast<double>(n) * l0;
  return c;
}

long Cuboid::particles_along(int axis, double l0) const { return std::max(1L, std::lround(size_[axis] / l0)); }

std::string Cuboid::describe(double l0, int dim) const {
  const Vec3 e = extent(l0, dim);
  return fmt::format("{:.4g} x {:.4g} x {:.4g} m", e.x(), e.y(), e.z());
}

}  // namespace systems::shapes
