// SPDX-License-Identifier: MIT
#include "systems/observe/draft.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/parallel.hpp"
#include "systems/observe/body_lookup.hpp"
#include "systems/observe/fluid_neighbours.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::observe {

Draft::Draft(engine::SystemArgs& a)
    : name_(a.params.require_string("name", "")), body_(floe_body_index(a, "body")), l0_(a.scene.spacing), dim_(a.scene.dimension) {
  x_ = a.params.require_real("gauge_x", {}, "x of the water-level gauge, away from the floe [m]");
  if (dim_ == 3) y_ = a.params.require_real("gauge_y", {}, "y of the water-level gauge [m]");
}

void Draft::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().read<engine::BodyStore>().write<engine::Observables>();
}

void Draft::run(engine::StepContext& ctx) {
  const auto pos = ctx.read<engine::Position>();
  const auto& inter = ctx.resource<Interactions>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const double level = common::parallel_max(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    if (std::abs(pos[si].x() - x_) > l0_ || (dim_ == 3 && std::abs(pos[si].y() - y_) > l0_)) return -1e300;
    if (fluid_neighbours(inter, si, fluid) < 3) return -1e300;
    return pos[si].z();
  });
  double bottom = 1e300;
  for (Index i : ctx.resource<engine::BodyStore>().bodies[as_size(body_)].particles)
    bottom = std::min(bottom, pos[as_size(i)].z());
  ctx.resource_mut<engine::Observables>().set(name_, (level + 0.5 * l0_) - (bottom - 0.5 * l0_));
}

}  // namespace systems::observe
