// SPDX-License-Identifier: MIT
#include "systems/mps/collision.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::mps {

Collision::Collision(engine::SystemArgs& a) {
  distance_ = a.params.get_real("collision_distance", 0.8, engine::Bounds::open_closed(0.0, 1.5),
                                "alpha1: collision distance in units of l0") * a.scene.spacing;
  restitution_ = a.params.get_real("restitution", 0.2, engine::Bounds::closed(0.0, 1.0), "alpha2: coefficient of restitution");
}

void Collision::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<NeighbourList>()
      .write<engine::Position>()
      .write<engine::Velocity>()
      .write<CollisionVelocityChange>();
}

void Collision::run(engine::StepContext& ctx) {
  const double dt = ctx.clock().dt;
  const auto& nl = ctx.resource<NeighbourList>();
  auto pos = ctx.write<engine::Position>();
  auto vel = ctx.write<engine::Velocity>();
  auto du = ctx.write<CollisionVelocityChange>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const double d2 = distance_ * distance_;
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    Vec3 change = Vec3::Zero();
    for (std::size_t k = nl.begin(si); k < nl.end(si); ++k) {
      const Index j = nl.index[k];
      const auto sj = as_size(j);
      const Vec3 rij = pos[sj] - pos[si];
      const double r2 = rij.squaredNorm();
      if (r2 > d2 || r2 == 0.0) continue;
      const double approach = rij.dot(vel[sj] - vel[si]);
      if (approach >= 0.0) continue;
      const double alpha3 = fluid.contains(j) ? 2.0 : 1.0;
      change += ((1.0 + restitution_) / alpha3) * (approach / r2) * rij;
    }
    du[si] = change;
  });
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    vel[si] += du[si];
    pos[si] += dt * du[si];
  });
}

}  // namespace systems::mps
