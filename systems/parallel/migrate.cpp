// SPDX-License-Identifier: MIT
#include "systems/parallel/migrate.hpp"

#include "engine/parallel/decomposition.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/neighbour/skin_check.hpp"

#include <fmt/format.h>

namespace systems::parallel {

Migrate::Migrate(engine::SystemArgs& a) : gravity_(a.scene.gravity.norm()) {
  balance_every_ = a.params.get_int("balance_every", 1, engine::Bounds::closed(1, 1e9),
                                    "move the slab cuts to balance the ranks every N halo rebuilds");
  // What a particle costs a step, by kind: fluid rows carry every operator and the PPE; wall
  // rows only the PPE and the number density (~0.3 of a fluid row, docs/scaling.md); dummy and
  // inner particles have no row.
  weights_ = a.params.get_real_list("balance_weights", {1.0, 0.3, 0.0, 0.3, 0.0}, engine::Bounds::closed(0.0, 1e6),
                                    "balance weight of a particle of each kind (fluid, wall, dummy, floe_wall, floe_inner)");
  if (weights_.size() != kParticleKindCount)
    a.params.fail("balance_weights", fmt::format("{} values given; accepted: one per particle kind ({})", weights_.size(),
                                                 kParticleKindCount));
}

std::string Migrate::describe() const { return fmt::format("rebalance every {} halo rebuilds", balance_every_); }

void Migrate::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<engine::Position>()
      .read<engine::Velocity>()
      .read<PositionAtNeighbourBuild>()
      .read<engine::BodyId>()
      .write<engine::Structural>()  // particles leave, arrive and are appended as ghosts
      .write<engine::BodyStore>()   // each body's particle list, renumbered
      .write<NeighbourList>()       // the rebuild it asks for
      .write<engine::parallel::Decomposition>()
      .write<engine::Communication>();
}

void Migrate::setup(engine::StepContext& ctx) {
  // Before the first balance, which the run's start makes (engine/parallel/decomposition.hpp).
  ctx.resource_mut<engine::parallel::Decomposition>().weights = weights_;
}

void Migrate::run(engine::StepContext& ctx) {
  auto& list = ctx.resource_mut<NeighbourList>();
  bool local = list.builds == 0;
  if (!local)
    local = neighbour::skin_exceeded(ctx.read<engine::Position>(), ctx.read<PositionAtNeighbourBuild>(),
                                     ctx.read<engine::Velocity>(), ctx.clock().dt, gravity_, list.skin);
  if (ctx.all_max(local ? 1.0 : 0.0) == 0.0) return;

  auto& d = ctx.resource_mut<engine::parallel::Decomposition>();
  auto& store = ctx.exchange_store({});
  ctx.communicate([&] {
    if (d.rebuilds % balance_every_ == 0) d.slabs->balance(d.comm, store, d.weights);
    d.exchange->migrate(store, *d.slabs);
    d.exchange->build_halo(store, *d.slabs, list.halo_width);
  });
  ++d.rebuilds;
  // Each body's particles at their new places (owned and ghosts: a prescribed motion moves both).
  ctx.resource_mut<engine::BodyStore>().index_particles(ctx.read<engine::BodyId>());
  list.rebuild_requested = true;
  const auto& st = d.exchange->stats();
  ctx.report("halo_ghosts", static_cast<double>(st.ghosts_in), engine::OverRanks::Sum);
  ctx.report("migrated_in", static_cast<double>(st.migrated_in), engine::OverRanks::Sum);
}

}  // namespace systems::parallel
