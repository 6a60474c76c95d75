// SPDX-License-Identifier: MIT
#pragma once
#include "systems/scene/floe_shape.hpp"

#include <vector>

namespace systems::shapes {

/// A vertical circular cylinder (a pancake or a cored ice floe): `radius` and `height` [m],
/// axis along z of the body frame. On the lattice: n_z = round(height / l0) layers, each the
/// columns (i + 1/2 - M) l0, (j + 1/2 - M) l0 (M = ceil(radius / l0)) whose centre lies within
/// the radius, so the disc is symmetric about the axis and its centroid is on it. The shell is
/// the top and bottom layers and every column with a neighbour column (of the eight around it)
/// outside the disc: the same Chebyshev rule that makes a tank's wall layer, so no fluid
/// particle sees an inner particle closer than a floe-wall one. The floe's mass and inertia
/// come from its particles (engine), so they are those of the lattice's cells: the closed forms
/// I_zz = m R^2 / 2, I_xx = I_yy = m (3 R^2 + H^2) / 12 hold with R the radius of equal area
/// (sqrt(cells l0^2 / pi)) to the lattice's resolution. 3D only: a 2D section of a vertical
/// cylinder is a rectangle (shape = "cuboid"). Scene: `[[floe]] shape = "cylinder"`.
class Cylinder final : public scene::FloeShape {
 public:
  static constexpr std::string_view kName = "cylinder";
  explicit Cylinder(scene::FloeShapeArgs& args);

  scene::ShapeLattice lattice(double l0, int dim) const override;
  double particle_count(double l0, int dim) const override;
  double largest_face_particles(double l0, int dim) const override;
  engine::Vec3 extent(double l0, int dim) const override;
  bool near(const engine::Vec3& local, double margin, double l0, int dim) const override;
  std::unique_ptr<scene::FloeShape> with_particles_along(int, long, double) const override { return nullptr; }
  long particles_along(int axis, double l0) const override;
  std::string describe(double l0, int dim) const override;

 private:
  bool in_disc(long i, long j) const;  ///< column (i, j), 0 <= i, j < 2 M
  double x_of(long i) const { return (static_cast<double>(i) + 0.5 - static_cast<double>(m_)) * l0_; }
  double radius_ = 0.0, l0_ = 0.0;
  long m_ = 0, layers_ = 1;
  long columns_ = 0;  ///< columns inside the disc
};

}  // namespace systems::shapes
