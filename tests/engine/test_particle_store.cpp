// SPDX-License-Identifier: MIT
#include "engine/store/core_components.hpp"
#include "engine/store/particle_store.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

using namespace engine;

namespace {
// The engine's store knows kinds only by number and name; a test enumeration stands for the
// systems' ParticleKind.
enum class TestKind : std::uint8_t { A, B, C, D, E };
void set_counts(ParticleStore& s, const std::vector<Index>& counts) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < counts.size(); ++k) names.push_back("kind" + std::to_string(k));
  s.set_layout(names, counts);
}
struct Scratch : Component<double> {
  static constexpr std::string_view kName = "scratch";
  static constexpr std::string_view kUnits = "1";
};
}  // namespace

TEST_CASE("ParticleStore.kinds_are_contiguous_ranges_in_kind_order") {
  ParticleStore s;
  set_counts(s, {3, 2, 4, 1, 1});
  CHECK(s.size() == 11);
  CHECK(s.range(TestKind::A).begin == 0);
  CHECK(s.range(TestKind::A).end == 3);
  CHECK(s.range(TestKind::B).begin == 3);
  CHECK(s.range(TestKind::C).end == 9);
  CHECK(s.range(TestKind::D).begin == 9);
  CHECK(s.range(TestKind::E).end == 11);
  CHECK(s.range(TestKind::A, TestKind::B).size() == 5);
  CHECK(s.kind_of(4) == 1);
  CHECK(s.kind_of(10) == 4);
  CHECK(s.kind_count() == 5);
  CHECK(s.kind_name(3) == "kind3");
}

TEST_CASE("ParticleStore.columns_are_declared_once_and_sized_with_the_store") {
  ParticleStore s;
  auto& a = s.declare<Scratch>();
  set_counts(s, {5, 0, 0, 0, 0});
  CHECK(&a == &s.column<Scratch>());
  CHECK(s.column<Scratch>().size() == 5);
  CHECK(s.column<Position>().size() == 5);  // declared on first use, at the store's size
}

TEST_CASE("ParticleStore.permute_reorders_every_column_inside_the_range_only") {
  ParticleStore s;
  set_counts(s, {4, 2, 0, 0, 0});
  auto& id = s.column<ParticleId>();
  auto& x = s.column<Scratch>();
  for (int i = 0; i < 6; ++i) id[static_cast<std::size_t>(i)] = i, x[static_cast<std::size_t>(i)] = 10.0 * i;
  const std::vector<Index> perm{2, 0, 3, 1};  // new k takes old perm[k]
  s.permute(0, perm);
  CHECK(id == std::vector<std::int32_t>{2, 0, 3, 1, 4, 5});
  CHECK(x == std::vector<double>{20, 0, 30, 10, 40, 50});
}

TEST_CASE("ParticleStore.permute_in_place_equals_a_gather_for_any_cycle_structure") {
  // The permutation runs cycle by cycle in place; a gather into a copy is the reference. A
  // shuffled permutation has cycles of many lengths and fixed points; the identity and one
  // long cycle are the extremes.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 1 + rng() % 200, begin = rng() % 7;
    std::vector<Index> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    if (trial == 1) std::rotate(perm.begin(), perm.begin() + 1, perm.end());  // one cycle of n
    if (trial > 1) std::shuffle(perm.begin(), perm.end(), rng);
    ParticleStore s;
    set_counts(s, {static_cast<Index>(begin + n + 3), 0, 0, 0, 0});
    auto& x = s.column<Scratch>();
    auto& p = s.column<Position>();
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 1.5 * static_cast<double>(i), p[i] = Vec3(1.0 * i, 2.0 * i, -1.0 * i);
    const auto x0 = x;
    const auto p0 = p;
    s.permute(begin, perm);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const std::size_t from = i >= begin && i < begin + n ? begin + as_size(perm[i - begin]) : i;
      wrong += x[i] != x0[from] || p[i] != p0[from];
    }
    CAPTURE(trial);
    CHECK(wrong == 0);
  }
}

TEST_CASE("ParticleStore.reassemble_keeps_chosen_particles_and_makes_room_for_ghosts") {
  // What a domain decomposition does at a migration: keep some particles of each kind, make
  // room for others (default values until unpacked), and mark the last of each kind as ghosts.
  ParticleStore s;
  set_counts(s, {3, 2, 0, 0, 0});
  auto& id = s.column<ParticleId>();
  auto& x = s.column<Position>();
  for (int i = 0; i < 5; ++i) id[static_cast<std::size_t>(i)] = 10 + i, x[static_cast<std::size_t>(i)] = Vec3(i, 0, 0);
  CHECK(s.owned_range(TestKind::A).size() == 3);
  CHECK(s.ghost_count() == 0);
  // Kind A keeps particles 2 and 0 and gains one ghost; kind B keeps 4 and has two ghosts.
  const std::vector<Index> from{2, 0, -1, 4, -1, -1};
  s.reassemble({2, 1, 0, 0, 0}, {1, 2, 0, 0, 0}, from);
  CHECK(s.size() == 6);
  CHECK(s.range(TestKind::A).size() == 3);
  CHECK(s.owned_range(TestKind::A).size() == 2);
  CHECK(s.ghost_range(TestKind::A).begin == 2);
  CHECK(s.range(TestKind::B).begin == 3);
  CHECK(s.ghost_count() == 3);
  CHECK(s.ghost_range(TestKind::B).size() == 2);
  CHECK(s.column<ParticleId>() == std::vector<std::int32_t>{12, 10, 0, 14, 0, 0});
  CHECK(s.column<Position>()[0] == Vec3(2, 0, 0));
  CHECK(s.column<Position>()[2] == Vec3::Zero());
  // Two ghosts in kind B, but reassemble was told one owned and no ghost: refused.
  CHECK_THROWS_AS(s.reassemble({2, 1, 0, 0, 0}, {1, 0, 0, 0, 0}, from), std::logic_error);
}
