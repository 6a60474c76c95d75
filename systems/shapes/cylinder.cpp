// SPDX-License-Identifier: MIT
#include "systems/shapes/cylinder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace systems::shapes {

using engine::Vec3;

Cylinder::Cylinder(scene::FloeShapeArgs& a) : l0_(a.scene.spacing) {
  if (a.scene.dimension != 3)
    a.table.fail("shape", "\"cylinder\" needs dimension = 3 (a 2D section of a vertical cylinder is a rectangle: use "
                          "shape = \"cuboid\")");
  radius_ = a.table.require_real("radius", engine::Bounds::positive(), "radius of the cylinder [m] (shape = \"cylinder\")");
  const double height = a.table.require_real("height", engine::Bounds::positive(),
                                             "height of the cylinder along its axis, z of the floe's frame [m]");
  // Beyond 10^7 particles across, the lattice could not be built anyway (and the counts below
  // would overflow); the memory estimate refuses far smaller floes.
  constexpr double kMostAcross = 1e7;
  if (!(radius_ / l0_ < kMostAcross))
    a.table.fail("radius", fmt::format("{} m is more than {:.0g} particle spacings: a smaller radius or a larger spacing", radius_,
                                       kMostAcross));
  if (!(height / l0_ < kMostAcross))
    a.table.fail("height", fmt::format("{} m is more than {:.0g} particle spacings: a smaller height or a larger spacing", height,
                                       kMostAcross));
  layers_ = std::lround(height / l0_);
  if (layers_ < 3)
    a.table.fail("height", fmt::format("{} m is {} particle layer(s) at l0 = {} m; a floe needs at least 3: a larger height or "
                                       "a smaller spacing", height, layers_, l0_));
  m_ = static_cast<long>(std::ceil(radius_ / l0_ - 1e-9));
  // A floe needs a shell around inner particles in every direction: 3 particles across (the
  // disc is centred between columns, so its widest row holds an even number: at least 4).
  if (m_ < 5000 && particles_along(0, l0_) < 3)
    a.table.fail("radius", fmt::format("{} m gives {} particle(s) across at l0 = {} m; a floe needs at least 3 (radius >= "
                                       "{:.3g} m): a larger radius or a smaller spacing",
                                       radius_, particles_along(0, l0_), l0_, std::sqrt(2.5) * l0_));
  // The memory estimate must not be a loop over a huge disc: beyond 10^8 columns, the area.
  const double side = 2.0 * static_cast<double>(m_);
  if (side * side > 1e8) {
    columns_ = std::lround(std::numbers::pi * radius_ * radius_ / (l0_ * l0_));
    return;
  }
  for (long i = 0; i < 2 * m_; ++i)
    for (long j = 0; j < 2 * m_; ++j) columns_ += in_disc(i, j) ? 1 : 0;
}

bool Cylinder::in_disc(long i, long j) const {
  if (i < 0 || j < 0 || i >= 2 * m_ || j >= 2 * m_) return false;
  const double x = x_of(i), y = x_of(j);
  return x * x + y * y <= radius_ * radius_ * (1.0 + 1e-12);
}

scene::ShapeLattice Cylinder::lattice(double l0, int) const {
  scene::ShapeLattice out;
  out.offset.reserve(engine::as_size(columns_ * layers_));
  out.shell.reserve(out.offset.capacity());
  const double z0 = -0.5 * static_cast<double>(layers_) * l0;
  for (long i = 0; i < 2 * m_; ++i)
    for (long j = 0; j < 2 * m_; ++j) {
      if (!in_disc(i, j)) continue;
      bool rim = false;
      for (long di = -1; di <= 1; ++di)
        for (long dj = -1; dj <= 1; ++dj) rim = rim || !in_disc(i + di, j + dj);
      for (long k = 0; k < layers_; ++k) {
        out.offset.emplace_back(x_of(i), x_of(j), z0 + (static_cast<double>(k) + 0.5) * l0);
        out.shell.push_back(rim || k == 0 || k == layers_ - 1 ? 1 : 0);
      }
    }
  return out;
}

double Cylinder::particle_count(double, int) const { return static_cast<double>(columns_ * layers_); }

double Cylinder::largest_face_particles(double, int) const {
  // The caps are the largest flat faces unless the cylinder is tall: then the flat strip of
  // columns at the disc's extreme x (its side's widest flat run) times the layers.
  long strip = 0;
  for (long i = 0; i < 2 * m_ && strip == 0; ++i)
    for (long j = 0; j < 2 * m_; ++j) strip += in_disc(i, j) ? 1 : 0;
  return static_cast<double>(std::max(columns_, strip * layers_));
}

Vec3 Cylinder::extent(double l0, int) const {
  const double across = static_cast<double>(particles_along(0, l0)) * l0;
  return {across, across, static_cast<double>(layers_) * l0};
}

long Cylinder::particles_along(int, double) const {
  // The widest row of the disc is the one through the axis (j = M - 1 and M are equal).
  long n = 0;
  for (long i = 0; i < 2 * m_; ++i) n += in_disc(i, m_) ? 1 : 0;
  return n;
}

bool Cylinder::near(const Vec3& local, double margin, double l0, int) const {
  if (!(std::abs(local.z()) < 0.5 * static_cast<double>(layers_ - 1) * l0 + margin)) return false;
  const double reach = static_cast<double>(m_) * l0 + margin;  // beyond it no column is near
  if (!(std::abs(local.x()) < reach && std::abs(local.y()) < reach)) return false;
  // Columns whose centre is closer than `margin` along x and along y (margin < l0: at most two
  // per axis).
  const double u = local.x() / l0 + static_cast<double>(m_) - 0.5, v = local.y() / l0 + static_cast<double>(m_) - 0.5;
  const double w = margin / l0;
  for (long i = static_cast<long>(std::ceil(u - w)); i <= static_cast<long>(std::floor(u + w)); ++i)
    for (long j = static_cast<long>(std::ceil(v - w)); j <= static_cast<long>(std::floor(v + w)); ++j)
      if (in_disc(i, j) && std::abs(x_of(i) - local.x()) < margin && std::abs(x_of(j) - local.y()) < margin) return true;
  return false;
}

std::string Cylinder::describe(double l0, int) const {
  const double equal_area = std::sqrt(static_cast<double>(columns_) * l0 * l0 / std::numbers::pi);
  return fmt::format("cylinder of radius {:.4g} m ({} columns; radius of equal area {:.4g} m), height {:.4g} m", radius_,
                     columns_, equal_area, static_cast<double>(layers_) * l0);
}

}  // namespace systems::shapes
