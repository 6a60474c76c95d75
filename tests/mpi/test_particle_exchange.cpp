// SPDX-License-Identifier: MIT
// The domain decomposition of the particle store (engine/parallel): on 1, 2 and 4 ranks, a cloud
// of particles of three kinds is cut into slabs, balanced, moved and migrated, and after every
// operation each rank must hold exactly the particles its slab contains — each particle owned
// by one rank, carrying all its columns — plus, as ghosts, exactly the other ranks' particles
// within the halo width (found here by brute force over the whole cloud, which every rank can
// compute). Positions come from a formula of the particle's id, so the expected values are
// bitwise the ones the ranks computed.
#include "engine/parallel/particle_exchange.hpp"
#include "engine/run/simulation.hpp"
#include "engine/store/core_components.hpp"
#include "systems/register_builtin.hpp"
#include "tests/mpi/ranks.hpp"

#include <doctest/doctest.h>
#include <mpi.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace {

struct TestValue : engine::Component<double> {
  static constexpr std::string_view kName = "test_value";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = false;
};

constexpr int kParticles = 6000;
const std::vector<engine::Index> kPerKind{3000, 2000, 1000};
constexpr double kLength = 2.0;  // the cloud spans [0, 2) x [0, 1) x [0, 1); slabs cut along x

std::size_t kind_of_id(int id) { return id < 3000 ? 0 : id < 5000 ? 1 : 2; }

// A hash-based coordinate in [0, 1): the same on every rank.
double unit(int id, int axis) {
  std::uint64_t z = static_cast<std::uint64_t>(id) * 3 + static_cast<std::uint64_t>(axis) + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

// Position of particle id after `moves` moves: each move shifts it along x by up to +-0.45
// (across one or two slabs on 4 ranks), kept inside the cloud.
engine::Vec3 position_of(int id, int moves) {
  engine::Vec3 x(kLength * unit(id, 0), unit(id, 1), unit(id, 2));
  for (int m = 1; m <= moves; ++m) x.x() = std::clamp(x.x() + 0.45 * std::sin(7.0 * id + m), 0.0, kLength - 1e-9);
  return x;
}
double value_of(int id, int version) { return 3.0 * id + 0.25 + version; }

// Every rank fills the same whole cloud, kind by kind in id order.
void fill_whole_cloud(engine::ParticleStore& s) {
  s.set_layout({"a", "b", "c"}, kPerKind);
  auto& x = s.declare<engine::Position>();
  auto& id = s.declare<engine::ParticleId>();
  auto& v = s.declare<TestValue>();
  for (int i = 0; i < kParticles; ++i) {
    x[static_cast<std::size_t>(i)] = position_of(i, 0);
    id[static_cast<std::size_t>(i)] = i;
    v[static_cast<std::size_t>(i)] = value_of(i, 0);
  }
}

// Checks that this rank holds exactly its slab's particles and the ghosts within `width`.
void check_layout(engine::ParticleStore& s, const engine::parallel::SlabDecomposition& slabs, double width, int moves,
                  int version) {
  const int me = floe_test::this_rank();
  const auto& x = s.column<engine::Position>();
  const auto& id = s.column<engine::ParticleId>();
  const auto& v = s.column<TestValue>();
  std::vector<int> owned_ids, ghost_ids;
  for (std::size_t k = 0; k < s.kind_count(); ++k) {
    const auto own = s.owned_range(k), ghost = s.ghost_range(k);
    for (engine::Index i = own.begin; i < own.end; ++i) {
      const auto u = static_cast<std::size_t>(i);
      owned_ids.push_back(id[u]);
      CHECK(kind_of_id(id[u]) == k);
      CHECK(slabs.rank_of(x[u]) == me);
      CHECK(x[u] == position_of(id[u], moves));
      CHECK(v[u] == value_of(id[u], version));
    }
    for (engine::Index i = ghost.begin; i < ghost.end; ++i) {
      const auto u = static_cast<std::size_t>(i);
      ghost_ids.push_back(id[u]);
      CHECK(kind_of_id(id[u]) == k);
      CHECK(x[u] == position_of(id[u], moves));
    }
  }
  // Each particle is owned by exactly one rank.
  int n = static_cast<int>(owned_ids.size()), total = 0;
  MPI_Allreduce(&n, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  REQUIRE(total == kParticles);
  std::vector<int> counts(static_cast<std::size_t>(floe_test::rank_count())), displ(counts.size(), 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (std::size_t r = 1; r < counts.size(); ++r) displ[r] = displ[r - 1] + counts[r - 1];
  std::vector<int> all(static_cast<std::size_t>(kParticles));
  MPI_Allgatherv(owned_ids.data(), n, MPI_INT, all.data(), counts.data(), displ.data(), MPI_INT, MPI_COMM_WORLD);
  std::sort(all.begin(), all.end());
  for (int i = 0; i < kParticles; ++i) REQUIRE(all[static_cast<std::size_t>(i)] == i);
  // The ghosts are exactly the other ranks' particles within the width of this slab.
  std::vector<int> expected;
  for (int i = 0; i < kParticles; ++i) {
    const auto p = position_of(i, moves);
    if (slabs.rank_of(p) != me && slabs.distance_to(p, me) < width) expected.push_back(i);
  }
  std::sort(ghost_ids.begin(), ghost_ids.end());
  CHECK(ghost_ids == expected);
}

}  // namespace

TEST_CASE("ParticleExchange.slabs_hold_their_particles_and_halos_through_balance_refresh_and_migration") {
  engine::ParticleStore s;
  fill_whole_cloud(s);
  const int ranks = floe_test::rank_count(), me = floe_test::this_rank();
  engine::parallel::SlabDecomposition slabs(ranks, 0, 0.0, kLength);
  engine::parallel::ParticleExchange exchange(MPI_COMM_WORLD);

  // The start of a run: every rank built the whole scene and keeps its own (equal) slab.
  exchange.keep_own_slab(s, slabs);
  check_layout(s, slabs, 0.0, 0, 0);

  // Balance the cloud's count over the ranks, then move the particles there.
  slabs.balance(MPI_COMM_WORLD, s);
  exchange.migrate(s, slabs);
  const double width = 0.15;
  exchange.build_halo(s, slabs, width);
  check_layout(s, slabs, width, 0, 0);
  // Balanced to within a histogram bin at each of a slab's two cuts (a cut falls inside a bin
  // whose particles go one way or the other): the fullest of the 4096 bins over [0, 2).
  std::vector<int> bin(4096, 0);
  for (int i = 0; i < kParticles; ++i)
    ++bin[static_cast<std::size_t>(std::min(4095.0, std::floor(position_of(i, 0).x() / kLength * 4096)))];
  const int fullest = *std::max_element(bin.begin(), bin.end());
  const auto owned_here = static_cast<double>(s.size()) - s.ghost_count();
  CHECK(std::abs(owned_here - static_cast<double>(kParticles) / ranks) <= 2 * fullest);

  // Refresh: owners change a column, the ghosts see the new values, other columns untouched.
  auto& v = s.column<TestValue>();
  const auto& id = s.column<engine::ParticleId>();
  for (std::size_t k = 0; k < s.kind_count(); ++k) {
    for (auto i = s.owned_range(k).begin; i < s.owned_range(k).end; ++i)
      v[static_cast<std::size_t>(i)] = value_of(id[static_cast<std::size_t>(i)], 1);
    for (auto i = s.ghost_range(k).begin; i < s.ghost_range(k).end; ++i)
      v[static_cast<std::size_t>(i)] = std::numeric_limits<double>::quiet_NaN();
  }
  const std::vector<std::string> refreshed{"test_value"};
  exchange.refresh(s, refreshed);
  for (std::size_t k = 0; k < s.kind_count(); ++k)
    for (auto i = s.ghost_range(k).begin; i < s.ghost_range(k).end; ++i)
      CHECK(v[static_cast<std::size_t>(i)] == value_of(id[static_cast<std::size_t>(i)], 1));

  // Move every owned particle (many cross one or two cuts), migrate and rebuild the halo, twice,
  // the second time with a halo wider than a slab on 4 ranks (ghosts from two ranks away).
  for (int moves = 1; moves <= 2; ++moves) {
    auto& x = s.column<engine::Position>();
    for (std::size_t k = 0; k < s.kind_count(); ++k)
      for (auto i = s.owned_range(k).begin; i < s.owned_range(k).end; ++i)
        x[static_cast<std::size_t>(i)] = position_of(id[static_cast<std::size_t>(i)], moves);
    exchange.migrate(s, slabs);
    int out = exchange.stats().migrated_out, in = exchange.stats().migrated_in, sums[2] = {0, 0};
    int local[2] = {out, in};
    MPI_Allreduce(local, sums, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    CHECK(sums[0] == sums[1]);
    if (ranks > 1) CHECK(sums[0] > 0);
    const double w = moves == 1 ? width : 0.6;
    exchange.build_halo(s, slabs, w);
    check_layout(s, slabs, w, moves, 1);
    if (ranks == 4 && moves == 2 && (me == 1 || me == 2)) CHECK(exchange.stats().halo_neighbours == 3);
  }

  // Weighted balance: kinds weigh 1, 2 and 0.5; each slab gets a quarter of the weight.
  const std::vector<double> weight{1.0, 2.0, 0.5};
  slabs.balance(MPI_COMM_WORLD, s, weight);
  exchange.migrate(s, slabs);
  double mine = 0.0, heaviest_bin = 0.0, total = 0.0;
  for (std::size_t k = 0; k < s.kind_count(); ++k) mine += weight[k] * s.owned_range(k).size();
  std::vector<double> wbin(4096, 0.0);
  for (int i = 0; i < kParticles; ++i) {
    wbin[static_cast<std::size_t>(std::min(4095.0, std::floor(position_of(i, 2).x() / kLength * 4096)))] +=
        weight[kind_of_id(i)];
    total += weight[kind_of_id(i)];
  }
  heaviest_bin = *std::max_element(wbin.begin(), wbin.end());
  CHECK(std::abs(mine - total / ranks) <= 2.0 * heaviest_bin);
  check_layout(s, slabs, 0.0, 2, 1);
}

TEST_CASE("ParticleExchange.a_real_scene_keeps_every_column_of_every_particle_through_the_decomposition") {
  // The paper's case 1 in 3D at 5 mm (112k particles; its 5-mm gate needs l0 <= 5 mm): five kinds, every column the pipeline declares (doubles,
  // vectors, ints, bytes). After balance, migration and halo, every particle a rank holds,
  // owned or ghost, has bytewise the values of the undecomposed store, and the ghosts are the
  // particles within the neighbour cut-off of the slab.
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  engine::Simulation sim(std::string(FLOE_SOURCE_DIR) + "/scenes/paper_case1_3d.toml",
                         std::vector<std::string>{"spacing=0.005"}, registry);
  auto& store = sim.store();
  const std::size_t n = store.size();
  REQUIRE(n > 3000);
  // The whole store's bytes, column by column, and where each particle id sits in it.
  std::vector<std::vector<std::byte>> whole;
  for (const auto& [name, col] : store.columns()) {
    const auto* b = static_cast<const std::byte*>(col->data());
    whole.emplace_back(b, b + n * col->value_size());
  }
  const auto whole_x = store.column<engine::Position>();
  std::map<int, std::size_t> where;
  for (std::size_t i = 0; i < n; ++i) where[store.column<engine::ParticleId>()[i]] = i;
  REQUIRE(where.size() == n);

  const auto& info = sim.scene().info;
  engine::parallel::SlabDecomposition slabs(floe_test::rank_count(), 0, info.domain_min.x(), info.domain_max.x());
  engine::parallel::ParticleExchange exchange(MPI_COMM_WORLD);
  exchange.keep_own_slab(store, slabs);
  const std::vector<double> weight{1.0, 0.3, 0.0, 0.3, 0.0};  // fluid rows cost most; dummies have no row
  slabs.balance(MPI_COMM_WORLD, store, weight);
  exchange.migrate(store, slabs);
  const double width = 3.5 * 0.005;  // wider than the list's 2.5 l0 cut-off (r_e 2.1 l0 + skin 0.4 l0)
  exchange.build_halo(store, slabs, width);

  const auto& id = store.column<engine::ParticleId>();
  int mismatched = 0;
  std::size_t c = 0;
  for (const auto& [name, col] : store.columns()) {
    const auto size = col->value_size();
    const auto* b = static_cast<const std::byte*>(col->data());
    for (std::size_t i = 0; i < store.size(); ++i)
      if (std::memcmp(b + i * size, whole[c].data() + where.at(id[i]) * size, size) != 0) ++mismatched;
    ++c;
  }
  CHECK(mismatched == 0);
  std::size_t expected_ghosts = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (slabs.rank_of(whole_x[i]) != floe_test::this_rank() &&
        slabs.distance_to(whole_x[i], floe_test::this_rank()) < width)
      ++expected_ghosts;
  CHECK(static_cast<std::size_t>(store.ghost_count()) == expected_ghosts);
  long owned = static_cast<long>(store.size()) - store.ghost_count(), total = 0;
  MPI_Allreduce(&owned, &total, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  CHECK(total == static_cast<long>(n));
}
