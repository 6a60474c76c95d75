// SPDX-License-Identifier: MIT
// A whole MPS step on several ranks against the same scene on one process: the 3D hydrostatic
// tank decomposed into slabs (migration, halo, six refreshes a step, the PPE solved by hypre over
// the ranks) must give the single-process bed pressure and move every particle alike. Run by
// ctest as `mpiexec -n 1 | 2 | 4 test_mpi`; on one rank the "distributed" run is the serial one.
#include "engine/io/checkpoint.hpp"
#include "engine/parallel/decomposition.hpp"
#include "engine/run/simulation.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/parallel/register_parallel.hpp"
#include "systems/register_builtin.hpp"
#include "tests/mpi/ranks.hpp"
#include "tests/support/snapshot_bytes.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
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

/// The largest difference between a body's centre of mass (and its velocity) in the split run
/// and in the one-process run; and whether every rank holds the same bits of every body's state.
struct BodyAgreement {
  double position = 0.0, velocity = 0.0;
  bool same_on_every_rank = true;
};
BodyAgreement compare_bodies(engine::Simulation& serial, engine::Simulation& split) {
  const auto& s = serial.resources().get<engine::BodyStore>().bodies;
  const auto& d = split.resources().get<engine::BodyStore>().bodies;
  BodyAgreement a;
  std::vector<double> state;
  for (std::size_t b = 0; b < s.size(); ++b) {
    a.position = std::max(a.position, (d[b].com - s[b].com).norm());
    a.velocity = std::max(a.velocity, (d[b].velocity - s[b].velocity).norm());
    for (const auto* v : {&d[b].com, &d[b].velocity, &d[b].angular_momentum}) state.insert(state.end(), v->data(), v->data() + 3);
  }
  std::vector<double> low(state.size()), high(state.size());
  MPI_Allreduce(state.data(), low.data(), static_cast<int>(state.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(state.data(), high.data(), static_cast<int>(state.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  a.same_on_every_rank = low == high;
  return a;
}

/// Ranks that own particles of body `body`.
int ranks_holding(engine::Simulation& split, std::size_t body) {
  const auto& store = split.store();
  const auto* bid = static_cast<const std::int32_t*>(store.columns().at("body")->data());
  double mine = 0.0;
  for (std::size_t k = 0; k < store.kind_count(); ++k) {
    const auto r = store.owned_range(k);
    for (auto i = r.begin; i < r.end; ++i)
      if (bid[engine::as_size(i)] == static_cast<std::int32_t>(body)) mine = 1.0;
  }
  MPI_Allreduce(MPI_IN_PLACE, &mine, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return static_cast<int>(mine);
}

std::size_t body_index(engine::Simulation& sim, const std::string& label) {
  const auto& bodies = sim.resources().get<engine::BodyStore>().bodies;
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].label == label) return b;
  FAIL("no body ", label);
  return 0;
}

/// The built-in and the parallel systems (one registry for every test).
engine::SystemRegistry& registry() {
  static engine::SystemRegistry r;
  static const bool registered = (systems::register_builtin(r), systems::register_parallel(r), true);
  (void)registered;
  return r;
}

/// How a scene is loaded to run over the ranks of MPI_COMM_WORLD (slabs along x).
engine::LoadOptions on_ranks() {
  engine::LoadOptions load;
  load.distribution = std::make_shared<engine::parallel::SlabDistribution>(MPI_COMM_WORLD, 0, std::vector<double>{});
  return load;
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
  // l0 = 1 cm (~1,500 fluid particles), 0.05 s (61 steps: several halo rebuilds as the column
  // settles). Both PPEs are solved to 1e-10, far below the 1e-6 the bed pressure must match.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/hydrostatic_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.05", "output.snapshots=false",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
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
  // no_blocks_dry_3d at l0 = 1 cm to 0.12 s: the gate lifts (prescribed motion, its walls cross
  // no cut but move in every halo), the column collapses and the surge runs 0.1 m over the bed,
  // across the slab cuts; the halo is rebuilt and particles migrate most steps. The collision,
  // prediction and correction refreshes all matter here (a quiescent tank hardly tests them).
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/no_blocks_dry_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.12", "output.snapshots=false",
                                           "system.neighbour/cell_list.escaped_fluid=stop",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const auto& clock = serial.resources().get<engine::Clock>();
  while (clock.time < 0.12) {
    serial.step();
    split.step();
  }
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  // Both PPEs at 1e-10: what is left is round-off (sums in another order on each slab) grown by
  // the flow: measured 1.0e-11 m (2 ranks) and 8.4e-12 m (4 ranks). 1e-9 m = 1e-7 l0 is a
  // hundred times that (it was 1e-6 m), while a wrong halo moves particles by ~l0 dt u.
  CHECK(worst < 1e-9);
  const double front_serial = observable(serial, "front_x_m"), front_split = observable(split, "front_x_m");
  CHECK(front_serial > 0.2);
  CHECK(std::abs(front_split - front_serial) < 1e-9);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": dam break after ", clock.step, " steps, front ", front_split, " m against ",
            front_serial, ", largest position difference ", worst, " m");
}

// The same dam break in a fluid a thousand times more viscous than water (nu = 1e-3 m^2/s, still
// below the viscous step's limit at 1 cm): the viscous term of the prediction (Eq. 5) reads
// the velocities of the neighbours on the other side of a cut, which are right only if the
// ghosts were refreshed after the last correction; with water's viscosity that term is too
// small for a stale ghost to show (the water dam break above passes without that refresh:
// 3.4e-11 m). Both PPEs at 1e-10. Measured on 2 ranks: 6.6e-13 m; with parallel/refresh_corrected
// doing nothing, 3.0e-9 m. The bound, 1e-9 m (1e-7 l0), lies between.
TEST_CASE("DistributedRun.a_viscous_dam_break_on_several_ranks_moves_every_particle_as_one_process") {
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/no_blocks_dry_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.08", "output.snapshots=false", "fluid.viscosity=1e-3",
                                           "system.neighbour/cell_list.escaped_fluid=stop",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const auto& clock = serial.resources().get<engine::Clock>();
  while (clock.time < 0.08) {
    serial.step();
    split.step();
  }
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  CHECK(worst < 1e-9);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": viscous dam break after ", clock.step, " steps, largest position difference ",
            worst, " m");
}

TEST_CASE("DistributedRun.a_floe_straddling_the_cuts_falls_lands_and_rebounds_as_on_one_process") {
  // A 10 x 10 x 4-particle floe dropped 3 cm onto the dry bed (l0 = 5 mm), beside water at rest;
  // the slabs cut the solids evenly, so the floe lies across the cuts on 2 and 4 ranks: its bed
  // contacts (a few hundred pairs, ~100 sub-steps an impact) are found, counted for m_kl and
  // summed over the ranks at every sub-step. The floe's lattice is half a spacing off the bed's, so
  // its particles sit at equal distances from two bed tiles (a tie the partner search breaks by
  // particle id). Two landings by 0.23 s; the test ends at 0.25 s: later (0.298 s, measured) the
  // sub-step count N_dt = ceil(dt_f / Eq. 33 bound) falls within round-off of an integer and
  // differs by one from the one-process run's, which is the integrator's difference (~1e-6 m
  // after), not the decomposition's.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/tests/mpi/scenes/floe_lands_3d.toml";
  std::vector<std::string> overrides{"system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  if (floe_test::rank_count() > 1) overrides.push_back("system.parallel/migrate.balance_weights=[0, 1, 1, 1, 1]");
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const std::size_t floe = body_index(serial, "F");
  const auto& clock = serial.resources().get<engine::Clock>();
  serial.step(), split.step();
  const int holders = ranks_holding(split, floe);
  if (floe_test::rank_count() > 1) CHECK(holders >= 2);
  double worst_position = 0.0, worst_velocity = 0.0;
  bool lockstep = true;
  // diagnostics.csv's values (each diagnostic combined over the ranks by its rule) against the
  // one-process run's, every step: counts exactly, the rest to the 1e-6 relative the bodies and
  // particles agree to (round-off in another summation order, grown by the stiff contacts).
  // (Not ppe_iterations: hypre's BoomerAMG-PCG against floe's AMG-PCG, two solvers.)
  const std::vector<std::string> counted{"fluid_count", "surface_fluid", "ppe_unknowns", "dem_candidates", "dem_pairs",
                                         "dem_substeps", "dem_searches"};
  const std::vector<std::string> measured{"kinetic_energy", "mean_pnd_error", "max_speed", "courant",
                                          "dem_max_overlap_l0", "dem_eq33_ratio"};
  std::vector<std::string> names = counted;
  names.insert(names.end(), measured.begin(), measured.end());
  std::vector<double> worst_diagnostic(names.size(), 0.0);
  double most_pairs = 0.0;
  while (clock.time < 0.25) {
    serial.step(), split.step();
    const auto b = compare_bodies(serial, split);
    worst_position = std::max(worst_position, b.position), worst_velocity = std::max(worst_velocity, b.velocity);
    lockstep = lockstep && b.same_on_every_rank;
    const auto run = split.diagnostics().over_ranks(names, split.communicator());
    for (std::size_t c = 0; c < names.size(); ++c) {
      const double one = serial.diagnostics().get(names[c], std::nan(""));
      REQUIRE_MESSAGE(std::isfinite(one), names[c]);
      const double scale = c < counted.size() ? 1.0 : std::max(std::abs(one), 1e-300);
      worst_diagnostic[c] = std::max(worst_diagnostic[c], std::isfinite(run[c]) ? std::abs(run[c] - one) / scale : 1e300);
    }
    most_pairs = std::max(most_pairs, serial.diagnostics().get("dem_pairs"));
  }
  for (std::size_t c = 0; c < names.size(); ++c) {
    CAPTURE(names[c]);
    if (c < counted.size()) CHECK(worst_diagnostic[c] == 0.0);
    else CHECK(worst_diagnostic[c] < 1e-6);
  }
  CHECK(most_pairs >= 100.0);  // the floe's whole face (10 x 10 particles) touched the bed
  // It landed twice (first contact at 0.078 s, rebound ratio 0.86 for xi_n = 0.05) on every run.
  const auto& log = split.resources().get<systems::ContactLog>().bodies.at(floe);
  CHECK(log.contacts_begun >= 2);
  const auto& serial_log = serial.resources().get<systems::ContactLog>().bodies.at(floe);
  CHECK(log.contacts_begun == serial_log.contacts_begun);
  // The same sub-step schedule (N_dt from the Eq. 33 bound over all ranks' pairs): the contact
  // begins and ends at the same sub-step, so its times agree to round-off of the clock.
  CHECK(std::abs(log.first_begin - serial_log.first_begin) < 1e-12);
  CHECK(std::abs(log.first_end - serial_log.first_end) < 1e-12);
  const double rebound = observable(split, "rebound_ratio"), rebound_serial = observable(serial, "rebound_ratio");
  CHECK(rebound_serial > 0.5);
  CHECK(std::abs(rebound - rebound_serial) < 1e-6 * rebound_serial);
  // Sums in another order (per rank, then over the ranks) differ by round-off; the stiff contact
  // amplifies it, but not to 1e-9 m (2e-7 l0) over two impacts: a pair counted twice or missed
  // changes m_kl by a pair's share (1/100 of a face) and the rebound by far more, and a partner
  // chosen differently in a tie changes the torque arm by half a spacing.
  CHECK(worst_position < 1e-9);
  CHECK(worst_velocity < 1e-6);
  CHECK(lockstep);  // every rank integrates the body from the same bits
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  CHECK(worst < 1e-9);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": floe on ", holders, " ranks, ", log.contacts_begun, " contacts begun, rebound ",
            rebound, " against ", rebound_serial, ", floe position difference ", worst_position, " m, velocity ",
            worst_velocity, " m/s, particles ", worst, " m");
  if (floe_test::this_rank() == 0)
    for (std::size_t c = 0; c < names.size(); ++c) MESSAGE("diagnostic ", names[c], ": worst difference ", worst_diagnostic[c]);
}

TEST_CASE("DistributedRun.paper_case_1_with_floes_across_the_cuts_moves_as_on_one_process") {
  // paper_case1_3d at l0 = 6.5 mm (the coarsest spacing that gives its 19.5 mm blocks three
  // layers) to 0.2 s: the gate lifts, the reservoir starts to drain under the four floating
  // blocks, which rock and touch one another from 0.16 s; on 2 ranks the cut runs through the
  // downstream blocks. Each block's pressure force is summed over the ranks holding its wall
  // particles; their contacts as in the test above. Both PPEs at 1e-10.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/paper_case1_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.0065", "end_time=0.2", "output.snapshots=false",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const auto& clock = serial.resources().get<engine::Clock>();
  double worst_position = 0.0;
  bool lockstep = true;
  while (clock.time < 0.2) {
    serial.step(), split.step();
    const auto b = compare_bodies(serial, split);
    worst_position = std::max(worst_position, b.position);
    lockstep = lockstep && b.same_on_every_rank;
  }
  int touched = 0;
  for (const auto& e : split.resources().get<systems::ContactLog>().bodies) touched += e.contacts_begun > 0;
  CHECK(touched >= 2);
  // The dam-break test's bound (1e-6 m = 1.5e-4 l0): round-off grown by the flow, measured at
  // ~1e-10 m for the blocks; a floe's pressure force taken twice or not at all near a cut moves it
  // by ~1e-4 m in a step.
  CHECK(worst_position < 1e-6);
  CHECK(lockstep);
  for (const char* b : {"max_dx_A1", "max_dx_A2", "max_dx_B1", "max_dx_B2"})
    CHECK(std::abs(observable(split, b) - observable(serial, b)) < 1e-6);
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  CHECK(worst < 1e-6);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": case 1 after ", clock.step, " steps, ", touched,
            " blocks touched, block position difference ", worst_position, " m, particles ", worst, " m");
}

TEST_CASE("DistributedRun.escaped_fluid_is_parked_once_on_spots_shared_by_the_ranks") {
  // 18 particles (a 3 x 3 x 2 block beside the tank) fall out of the domain at 0.18 s, on the
  // last slab; their spots lie along the whole floor, on every slab.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/tests/mpi/scenes/spill_3d.toml";
  const std::vector<std::string> overrides{"system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const auto& clock = serial.resources().get<engine::Clock>();
  while (clock.time < 0.25) serial.step(), split.step();
  CHECK(split.diagnostics().get("fluid_parked") == 18.0);
  CHECK(serial.diagnostics().get("fluid_parked") == 18.0);
  // Parked particles are on the floor, at rest, each more than a cut-off from any other
  // particle; the tank's water moves as on one process.
  const auto& d = split.store();
  const auto* pos = static_cast<const engine::Vec3*>(d.columns().at("position")->data());
  const auto* vel = static_cast<const engine::Vec3*>(d.columns().at("velocity")->data());
  const auto fluid = d.owned_range(std::size_t{0});
  std::vector<double> parked;
  for (auto i = fluid.begin; i < fluid.end; ++i)
    if (pos[engine::as_size(i)].z() < -0.1) {
      CHECK(vel[engine::as_size(i)].norm() < 0.2);  // at rest when parked, one step of gravity since
      parked.insert(parked.end(), pos[engine::as_size(i)].data(), pos[engine::as_size(i)].data() + 3);
    }
  std::vector<int> counts(static_cast<std::size_t>(floe_test::rank_count()));
  const int mine = static_cast<int>(parked.size());
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> offsets(counts.size(), 0);
  for (std::size_t r = 1; r < counts.size(); ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<double> all(static_cast<std::size_t>(offsets.back() + counts.back()));
  MPI_Allgatherv(parked.data(), mine, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, MPI_COMM_WORLD);
  REQUIRE(all.size() == 18 * 3);
  double closest = 1e300;
  for (std::size_t a = 0; a < 18; ++a)
    for (std::size_t b = a + 1; b < 18; ++b)
      closest = std::min(closest, (engine::Vec3(all[3 * a], all[3 * a + 1], all[3 * a + 2]) -
                                   engine::Vec3(all[3 * b], all[3 * b + 1], all[3 * b + 2])).norm());
  CHECK(closest > 0.025);  // the neighbour list's cut-off at l0 = 1 cm: (2.1 + 0.4) l0
  const auto [worst, owned] = compare_particles(serial.store(), split.store());
  CHECK(owned == static_cast<double>(serial.store().size()));
  if (floe_test::this_rank() == 0) MESSAGE("ranks ", floe_test::rank_count(), ": 18 parked, closest pair of spots ", closest, " m");
}

TEST_CASE("DistributedRun.one_snapshot_series_holds_every_particle_once_from_the_ranks_files") {
  // The hydrostatic tank at 1 cm to 0.02 s, a snapshot every 0.01 s: each rank writes its owned
  // particles to snapshots.rank<r>.h5, rank 0 the index; together each frame holds every
  // particle exactly once (ids 0 .. N-1), as the one-process file does.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/hydrostatic_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.02", "output.snapshot_every=0.01", "output.checkpoint_every=0"};
  engine::Simulation split(file, overrides, registry(), on_ranks());
  engine::RunOptions opt;
  opt.out_dir = "mpi_snapshots_np" + std::to_string(floe_test::rank_count());
  opt.overwrite = true;
  split.run(opt);
  const auto total = static_cast<std::size_t>(compare_particles(split.store(), split.store()).owned);  // summed over the ranks
  MPI_Barrier(MPI_COMM_WORLD);
  if (floe_test::this_rank() != 0) return;
  const int ranks = floe_test::rank_count();
  std::ifstream index(opt.out_dir + "/snapshots.xmf");
  const std::string xmf((std::istreambuf_iterator<char>(index)), std::istreambuf_iterator<char>());
  for (const char* frame : {"snapshot_000000", "snapshot_000001", "snapshot_000002"}) {
    std::vector<char> seen(total, 0);
    std::size_t count = 0;
    for (int r = 0; r < ranks; ++r) {
      const std::string name = ranks > 1 ? fmt::format("snapshots.rank{:03d}.h5", r) : std::string("snapshots.h5");
      CHECK(xmf.find(name + ":/" + frame + "/position") != std::string::npos);
      const hid_t f = H5Fopen((opt.out_dir + "/" + name).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      REQUIRE(f >= 0);
      const hid_t set = H5Dopen2(f, (std::string("/") + frame + "/particle_id").c_str(), H5P_DEFAULT);
      REQUIRE(set >= 0);
      const hid_t space = H5Dget_space(set);
      hsize_t n = 0;
      H5Sget_simple_extent_dims(space, &n, nullptr);
      std::vector<std::int32_t> ids(n);
      if (n > 0) H5Dread(set, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data());
      H5Sclose(space), H5Dclose(set), H5Fclose(f);
      for (auto id : ids) {
        REQUIRE(id >= 0);
        REQUIRE(static_cast<std::size_t>(id) < total);
        CHECK(seen[static_cast<std::size_t>(id)] == 0);
        seen[static_cast<std::size_t>(id)] = 1;
      }
      count += n;
    }
    CHECK(count == total);
  }
  MESSAGE("ranks ", ranks, ": 3 frames of ", total, " particles in ", ranks, " file(s) and one index");
}

namespace {

std::string file_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// What a run on the ranks wrote that a resumed run must reproduce byte for byte: the tables rank
/// 0 writes, the snapshot index, and the datasets of every rank's snapshot file.
std::vector<std::pair<std::string, std::string>> run_output(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const char* name : {"observables.csv", "bodies.csv", "snapshots.xmf"}) out.emplace_back(name, file_text(dir + "/" + name));
  const int ranks = floe_test::rank_count();
  for (int r = 0; r < ranks; ++r) {
    const std::string name = ranks > 1 ? fmt::format("snapshots.rank{:03d}.h5", r) : std::string("snapshots.h5");
    std::string groups;
    for (const auto& g : floe_test::snapshot_datasets(dir + "/" + name)) groups += g;
    out.emplace_back(name, groups);
  }
  return out;
}

/// The same output, file by file (rank 0 reads every rank's file).
void check_same_output(const std::string& full, const std::string& resumed) {
  if (floe_test::this_rank() != 0) return;
  const auto a = run_output(full), b = run_output(resumed);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(a[i].first);
    CHECK(!a[i].second.empty());
    CHECK(a[i].second == b[i].second);
  }
}

}  // namespace

TEST_CASE("DistributedRun.a_run_resumed_from_the_ranks_checkpoints_gives_the_digits_of_the_run_that_went_on") {
  // The floe of the landing test to 0.16 s with its water at rest: once straight, once stopped at
  // 0.08 s (a checkpoint every 0.04 s: each rank its own file of its particles, ghosts, halo
  // lists and contact slots) and resumed on as many ranks. At 0.08 s the floe is 1 mm above the
  // bed: its 100 candidate slots (from 0.079 s) cross the checkpoint, and it lands at 0.081 s.
  // The resumed run refreshes the same ghosts, finds the same contacts and sub-steps, so its
  // tables and snapshots are the straight run's byte for byte. Then the moment a kill can leave:
  // rank 1 has not yet renamed its newest file (it still holds the 0.04-s one as its newest)
  // while the others have; the resume takes every rank back to 0.04 s and again gives the same
  // bytes.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/tests/mpi/scenes/floe_lands_3d.toml";
  const int ranks = floe_test::rank_count();
  const std::string tag = "_np" + std::to_string(ranks);
  std::vector<std::string> overrides{"end_time=0.16", "output.snapshots=true", "output.snapshot_every=0.04",
                                     "output.checkpoint_every=0.04"};
  if (ranks > 1) overrides.push_back("system.parallel/migrate.balance_weights=[0, 1, 1, 1, 1]");
  engine::RunOptions opt;
  opt.overwrite = true;
  opt.out_dir = "mpi_resume_full" + tag;
  {
    engine::Simulation full(file, overrides, registry(), on_ranks());
    REQUIRE(full.run(opt).status == engine::RunStatus::Done);
  }
  auto stopped_half_way = [&](const std::string& dir) {
    auto half = overrides;
    half.front() = "end_time=0.08";
    engine::Simulation part(file, half, registry(), on_ranks());
    engine::RunOptions o = opt;
    o.out_dir = dir;
    REQUIRE(part.run(o).status == engine::RunStatus::Done);
  };
  auto resume_to_the_end = [&](const std::string& dir) {
    engine::ResumeOptions ro;
    ro.end_time = 0.16;
    ro.load = on_ranks();
    auto sim = engine::Simulation::resume(dir, registry(), ro);
    engine::RunOptions o;
    o.out_dir = dir;
    const auto result = sim->run(o);
    MPI_Barrier(MPI_COMM_WORLD);
    return result;
  };
  const std::string part = "mpi_resume_part" + tag;
  stopped_half_way(part);
  const auto names = engine::checkpoint_names(floe_test::this_rank(), ranks);
  CHECK(std::filesystem::exists(part + "/" + names.current));
  CHECK(std::filesystem::exists(part + "/" + names.previous));
  const auto resumed = resume_to_the_end(part);
  CHECK(resumed.status == engine::RunStatus::Done);
  CHECK(resumed.resumed_from_step > 0);
  check_same_output(opt.out_dir, part);

  const std::string killed = "mpi_resume_killed" + tag;
  stopped_half_way(killed);
  if (ranks > 1 && floe_test::this_rank() == 1)
    std::filesystem::copy_file(killed + "/" + names.previous, killed + "/" + names.current,
                               std::filesystem::copy_options::overwrite_existing);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto again = resume_to_the_end(killed);
  CHECK(again.status == engine::RunStatus::Done);
  if (ranks > 1) CHECK(again.resumed_from_step < resumed.resumed_from_step);  // the 0.05-s checkpoint
  check_same_output(opt.out_dir, killed);
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", ranks, ": resumed from step ", resumed.resumed_from_step, " and, after the mixed renames, from step ",
            again.resumed_from_step, "; tables and snapshots the same bytes as the straight run");
}

TEST_CASE("DistributedRun.a_checkpoint_one_rank_cannot_write_stops_every_rank_with_that_ranks_message") {
  // The hydrostatic tank at 1 cm with a checkpoint every 0.01 s, in a folder where the last
  // rank's checkpoint cannot be staged (a folder stands where its .tmp file goes). The ranks
  // agree after staging: all of them end the run as a failed write naming that rank's file,
  // none waits for it in the next step's reductions, and no rank renames a checkpoint of a step
  // that not every rank could write.
  const int ranks = floe_test::rank_count(), last = ranks - 1;
  const std::string dir = "mpi_unwritable_np" + std::to_string(ranks);
  const auto blocked = engine::checkpoint_names(last, ranks).current;
  if (floe_test::this_rank() == 0) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir + "/" + blocked + ".tmp");
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/hydrostatic_3d.toml";
  engine::Simulation split(file, {"spacing=0.01", "end_time=0.02", "output.snapshots=false", "output.checkpoint_every=0.01"},
                           registry(), on_ranks());
  engine::RunOptions opt;
  opt.out_dir = dir;
  std::string error;  // run() ends with the failed write (after the summary), on every rank
  try {
    split.run(opt);
  } catch (const engine::WriteError& e) {
    error = e.what();
  }
  CAPTURE(error);
  CHECK(error.find(blocked) != std::string::npos);
  if (ranks > 1 && floe_test::this_rank() != last)
    CHECK(error.find("rank " + std::to_string(last) + " could not write its checkpoint") != std::string::npos);
  if (floe_test::this_rank() == 0) CHECK(file_text(dir + "/summary.json").find("\"status\": \"write_failed\"") != std::string::npos);
  const auto mine = engine::checkpoint_names(floe_test::this_rank(), ranks);
  CHECK(!std::filesystem::exists(dir + "/" + mine.current));  // nothing renamed
  if (floe_test::this_rank() != last) CHECK(!std::filesystem::exists(dir + "/" + mine.current + ".tmp"));  // staged, then discarded
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST_CASE("DistributedRun.a_pier_hit_by_a_floe_records_the_loads_of_one_process_on_several_ranks") {
  // scenes/pier_floe_impact_3d.toml at l0 = 1 cm to 0.13 s: the floe touches the pier at
  // 0.125 s. The slabs along x cut the tank; the pier and the floe lie on one or two ranks.
  // Each rank records the contact pairs it owns and the water's face sum of its own wall
  // particles; couple/structure_loads and couple/pressure_force sum them over the ranks. Every
  // step the pier's loads must be the one-process run's, to the round-off of another summation
  // order grown by the contact (1e-6 relative, as the floe landing above), and the same bits on
  // every rank.
  const std::string file = std::string(FLOE_SOURCE_DIR) + "/scenes/pier_floe_impact_3d.toml";
  const std::vector<std::string> overrides{"spacing=0.01", "end_time=0.13", "output.snapshots=false",
                                           "system.mps/pressure_poisson.tolerance=1e-10"};
  engine::Simulation serial(file, overrides, registry());
  engine::Simulation split(file, overrides, registry(), on_ranks());
  const auto& clock = serial.resources().get<engine::Clock>();
  double worst_water = 0.0, worst_floes = 0.0, largest_floes = 0.0;
  bool same_on_every_rank = true;
  while (clock.time < 0.13 - 1e-9) {
    serial.step(), split.step();
    const auto& s = serial.resources().get<systems::StructureLoadRecord>().structures.at(0);
    const auto& d = split.resources().get<systems::StructureLoadRecord>().structures.at(0);
    worst_water = std::max(worst_water, (d.water_force - s.water_force).norm() / std::max(s.water_force.norm(), 1e-3));
    worst_floes = std::max(worst_floes, (d.floes_force - s.floes_force).norm() / std::max(s.floes_force.norm(), 1e-3));
    worst_floes = std::max(worst_floes, (d.floes_peak_force - s.floes_peak_force).norm() / std::max(s.floes_peak_force.norm(), 1e-3));
    largest_floes = std::max(largest_floes, s.floes_peak_force.norm());
    std::vector<double> mine{d.water_force.x(), d.floes_force.x(), d.floes_peak_force.x()}, low(3), high(3);
    MPI_Allreduce(mine.data(), low.data(), 3, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(mine.data(), high.data(), 3, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    same_on_every_rank = same_on_every_rank && low == high;
  }
  if (floe_test::this_rank() == 0)
    MESSAGE("ranks ", floe_test::rank_count(), ": pier loads against one process, worst relative difference: water ", worst_water,
            ", floes ", worst_floes, " (largest floe force ", largest_floes, " N)");
  CHECK(largest_floes > 10.0);  // the floe hit the pier
  CHECK(worst_water < 1e-6);
  CHECK(worst_floes < 1e-6);
  CHECK(same_on_every_rank);
}
