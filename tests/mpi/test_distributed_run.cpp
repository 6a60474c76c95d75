// SPDX-License-Identifier: MIT
// A whole MPS step on several ranks against the same scene on one process: the 3D hydrostatic
// tank decomposed into slabs (migration, halo, six refreshes a step, the PPE solved by hypre over
// the ranks) must give the single-process bed pressure and move every particle alike. Run by
// ctest as `mpiexec -n 1 | 2 | 4 test_mpi`; on one rank the "distributed" run is the serial one.
#include "engine/parallel/decomposition.hpp"
#include "engine/run/simulation.hpp"
#include "engine/store/core_components.hpp"
#include "systems/parallel/register_parallel.hpp"
#include "systems/register_builtin.hpp"
#include "tests/mpi/ranks.hpp"

#include <doctest/doctest.h>
#include <mpi.h>

#include <cmath>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

/// The largest distance between a particle of the split run and the same particle (by id) of the
/// one-process run, over all ranks; and the owned particles summed over the ranks.
struct Agreement {
  double worst = 0.0, owned = 0.0;
};
Agreement compare_particles(const engine::ParticleStore& s, const engine::ParticleStore& d) {
  const auto* sid = static_cast<const std::int32_t*>(s.columns().at("particle_id")->data());
  const auto* spos = static_cast<const engine::Vec3*>(s.columns().at("position")->data());
  std::unordered_map<std::int32_t, std::size_t> where;
  for (std::size_t i = 0; i < s.size(); ++i) where[sid[i]] = i;
  const auto* did = static_cast<const std::int32_t*>(d.columns().at("particle_id")->data());
  const auto* dpos = static_cast<const engine::Vec3*>(d.columns().at("position")->data());
  Agreement a;
  for (std::size_t k = 0; k < d.kind_count(); ++k) {
    const auto r = d.owned_range(k);
    a.owned += static_cast<double>(r.size());
    for (auto i = r.begin; i < r.end; ++i)
      a.worst = std::max(a.worst, (dpos[engine::as_size(i)] - spos[where.at(did[engine::as_size(i)])]).norm());
  }
  MPI_Allreduce(MPI_IN_PLACE, &a.owned, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &a.worst, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return a;
}

double observable(engine::Simulation& sim, const std::string& name) {
  sim.observe();
  for (const auto& [n, v] : sim.resources().get<engine::Observables>().values)
    if (n == name) return v;
  FAIL("no observable ", name);
  return 0.0;
}

}  // namespace

TEST_CASE("DistributedRun.hydrostatic_tank_on_several_ranks_gives_the_single_process_bed_pressure_and_motion") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  systems::register_parallel(registry);
  // l0 = 1 cm (~1,500 fluid particles), 0.05 s (61 steps: several halo rebuilds as the column
  // settles). Both PPEs are solved to 1e-10, far below the 1e-6 the bed pressure must match.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/hydrostatic_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.05", "output.snapshots=false",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry);
  engine::LoadOptions load;
  load.distribution = std::make_shared<engine::parallel::SlabDistribution>(MPI_COMM_WORLD, 0, std::vector<double>{});
  engine::Simulation split(file, overrides, registry, load);
  const int ranks = floe_test::rank_count();
  CHECK(split.scene().info.ranks == ranks);

  const auto& clock = serial.resources().get<engine::Clock>();
  const auto& split_clock = split.resources().get<engine::Clock>();
  while (clock.time < 0.05) {
    serial.step();
    split.step();
    REQUIRE(split_clock.dt == doctest::Approx(clock.dt).epsilon(1e-9));  // the fastest particle, reduced
  }
  CHECK(clock.step > 50);

  // The bed pressure: the probe's least-squares fit summed over the ranks. The state is at
  // rest and damped, so the solvers' difference (both at 1e-10) does not grow: 1e-6 relative
  // (the bound) is ~1e4 times what it is measured to be.
  const double p_serial = observable(serial, "p_bed_Pa"), p_split = observable(split, "p_bed_Pa");
  CHECK(p_serial > 1000.0);
  CHECK(std::abs(p_split - p_serial) <= 1e-6 * p_serial);
  CHECK(observable(split, "volume_error") == doctest::Approx(observable(serial, "volume_error")).epsilon(1e-6));

  // Every particle owned by exactly one rank, where the serial run has it (1e-9 m = 1e-7 l0:
  // a missing ghost or a stale refresh would move a particle by O(l0 dt u) ~ 1e-5 m and more).
  const auto& s = serial.store();
  const auto& d = split.store();
  const auto [worst, owned] = compare_particles(s, d);
  CHECK(owned == static_cast<double>(s.size()));
  CHECK(worst < 1e-9);
  if (ranks > 1) CHECK(d.ghost_count() > 0);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", ranks, ": bed pressure ", p_split, " Pa against ", p_serial, " (relative ",
            std::abs(p_split - p_serial) / p_serial, "), largest position difference ", worst, " m");
}

TEST_CASE("DistributedRun.dam_break_with_a_lifting_gate_on_several_ranks_moves_every_particle_as_one_process") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  systems::register_parallel(registry);
  // no_blocks_dry_3d at l0 = 1 cm to 0.12 s: the gate lifts (prescribed motion, its walls cross
  // no cut but move in every halo), the column collapses and the surge runs 0.1 m over the bed,
  // across the slab cuts; the halo is rebuilt and particles migrate most steps. The collision,
  // prediction and correction refreshes all matter here (a quiescent tank hardly tests them).
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/no_blocks_dry_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.12", "output.snapshots=false",
                                           "system.neighbour/cell_list.escaped_fluid=stop",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry);
  engine::LoadOptions load;
  load.distribution = std::make_shared<engine::parallel::SlabDistribution>(MPI_COMM_WORLD, 0, std::vector<double>{});
  engine::Simulation split(file, overrides, registry, load);
  const auto& clock = serial.resources().get<engine::Clock>();
  while (clock.time < 0.12) {
    serial.step();
    split.step();
  }
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  // Both PPEs at 1e-10: what is left is round-off (sums in another order on each slab) grown by
  // the flow; 1e-6 m = 1e-4 l0 leaves that room, while a wrong halo moves particles by ~l0 dt u.
  CHECK(worst < 1e-6);
  const double front_serial = observable(serial, "front_x_m"), front_split = observable(split, "front_x_m");
  CHECK(front_serial > 0.2);
  CHECK(std::abs(front_split - front_serial) < 1e-6);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": dam break after ", clock.step, " steps, front ", front_split, " m against ",
            front_serial, ", largest position difference ", worst, " m");
}
