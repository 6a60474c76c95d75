// SPDX-License-Identifier: MIT
#pragma once
#include "systems/scene/floe_shape.hpp"

namespace systems::shapes {

/// A cuboid floe (the experiment's blocks, paper Table 3): `size` = edge lengths [m] in the
/// body frame, each rounded to whole particles n_a = round(size_a / l0) (at least 1; a floe
/// needs 3). The particles sit at the cell centres (i + 1/2) l0 of an n_x x n_y x n_z box
/// centred on the centre of mass; the outer layer is the shell (paper Fig. 5). In 2D the box is
/// one particle deep (y = 0). Scene: `[[floe]] shape = "cuboid"` (the default), `size = [...]`.
class Cuboid final : public scene::FloeShape {
 public:
  static constexpr std::string_view kName = "cuboid";
  explicit Cuboid(scene::FloeShapeArgs& args);

  scene::ShapeLattice lattice(double l0, int dim) const override;
  double particle_count(double l0, int dim) const override;
  double largest_face_particles(double l0, int dim) const override;
  engine::Vec3 extent(double l0, int dim) const override;
  bool near(const engine::Vec3& local, double margin, double l0, int dim) const override;
  std::unique_ptr<scene::FloeShape> with_particles_along(int axis, long n, double l0) const override;
  long particles_along(int axis, double l0) const override;
  std::string describe(double l0, int dim) const override;

 private:
  Cuboid() = default;
  std::array<long, 3> counts(double l0, int dim) const;
  engine::Vec3 size_ = engine::Vec3::Zero();
};

}  // namespace systems::shapes
