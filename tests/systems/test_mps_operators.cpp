// SPDX-License-Identifier: MIT
// Property tests of the MPS operators on lattices: each compares with a closed form and would
// fail if the kernel, lambda, n0 or the corrected gradient were wrong.
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"
#include "systems/mps/pressure_gradient.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

using namespace engine;
using systems::common::Kernel;

namespace {

/// A block of fluid alone in a large domain, with the given systems.
std::string block_scene(int dim, int n, const std::string& systems, double viscosity = 1e-6) {
  const double l0 = 0.01, L = n * l0;
  auto v = [&](double x, double y, double z) {
    return dim == 2 ? fmt::format("[{}, {}]", x, z) : fmt::format("[{}, {}, {}]", x, y, z);
  };
  return fmt::format(R"(
dimension = {0}
spacing = {1}
end_time = 1.0
gravity = {2}
systems = [{3}]
[domain]
min = {4}
max = {5}
[fluid]
viscosity = {6}
[time]
max_velocity = 1.0
[[fluid_block]]
min = {7}
max = {8}
)",
                     dim, l0, v(0, 0, 0), systems, v(-L, -L, -L), v(2 * L, 2 * L, 2 * L), viscosity, v(0, 0, 0),
                     v(L, L, L));
}

/// Particles at least r_e away from every face of the block [0, L]^d.
bool interior(const Vec3& r, double L, double margin, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (r[a] < margin || r[a] > L - margin) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("Kernel.n0_and_lambda_match_the_lattice_sums_in_closed_form") {
  // 2D, r_e = 2.1 l0: neighbours at 1 (x4), sqrt(2) (x4), 2 (x4) spacings.
  const double l0 = 1.0, re = 2.1;
  const Kernel k = Kernel::on_lattice(2, l0, re);
  const double w1 = re / 1 - 1, w2 = re / std::sqrt(2.0) - 1, w4 = re / 2 - 1;
  CHECK(k.n0 == doctest::Approx(4 * (w1 + w2 + w4)).epsilon(1e-14));
  CHECK(k.lambda == doctest::Approx(4 * (1 * w1 + 2 * w2 + 4 * w4) / k.n0).epsilon(1e-14));
  // 3D adds sqrt(3) (x8) and the 12 face diagonals; 6 axis neighbours at 2.
  const Kernel k3 = Kernel::on_lattice(3, l0, re);
  const double w3 = re / std::sqrt(3.0) - 1;
  CHECK(k3.n0 == doctest::Approx(6 * w1 + 12 * w2 + 8 * w3 + 6 * w4).epsilon(1e-14));
}

TEST_CASE("NumberDensity.equals_n0_inside_a_lattice") {
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const int n = dim == 2 ? 14 : 9;
    auto sim = floe_test::load_text(block_scene(dim, n, R"("mps/time_step", "neighbour/cell_list", "mps/number_density")"));
    sim->step();
    const auto& pos = sim->store().column<Position>();
    const auto& nd = sim->store().column<systems::NumberDensity>();
    const Kernel k = Kernel::on_lattice(dim, 0.01, 0.021);
    int checked = 0;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (!interior(pos[i], n * 0.01, 0.0215, dim)) {
        CHECK(nd[i] < k.n0 + 1e-12);  // a boundary particle never has more than a full support
        continue;
      }
      CHECK(nd[i] == doctest::Approx(k.n0).epsilon(1e-12));
      ++checked;
    }
    CHECK(checked > 10);
  }
}

namespace {
/// The list against brute force: pairs closer than the cutoff that it misses, entries beyond
/// the cutoff plus the float test's rounding margin, pairs within the cutoff, pairs at its edge.
struct ListCheck {
  std::size_t missing = 0, too_far = 0, pairs = 0, near_cutoff = 0;
};
ListCheck check_list(const systems::NeighbourList& list, const std::vector<Vec3>& moved, double extent) {
  const double cutoff = list.cutoff;
  const double beyond = cutoff + 8.0 * extent * std::ldexp(1.0, -24);
  ListCheck c;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    std::vector<char> listed(moved.size(), 0);
    for (std::size_t k = list.begin(i); k < list.end(i); ++k) {
      const auto j = static_cast<std::size_t>(list.index[k]);
      listed[j] = 1;
      c.too_far += (moved[j] - moved[i]).norm() >= beyond;
    }
    for (std::size_t j = 0; j < moved.size(); ++j) {
      if (j == i) continue;
      const double r = (moved[j] - moved[i]).norm();
      if (r < cutoff) ++c.pairs, c.missing += !listed[j];
      c.near_cutoff += std::abs(r - cutoff) < 0.01 * cutoff;
    }
  }
  return c;
}
}  // namespace

TEST_CASE("CellList.lists_every_pair_within_the_cutoff_and_none_beyond_its_rounding_margin") {
  // The candidate test runs in single precision on positions relative to the domain's corner;
  // the list must still hold every pair closer than the cutoff in double (the operators rely
  // on it), and nothing beyond the cutoff plus the rounding margin. A jittered block, so many
  // pairs sit near the cutoff; both layouts of the stencil (2D rows, 3D).
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const int n = dim == 2 ? 16 : 9;
    auto sim = floe_test::load_text(block_scene(dim, n, R"("mps/time_step", "neighbour/cell_list")"));
    auto& pos = sim->store().column<Position>();
    unsigned state = 7u;
    auto rnd = [&] {
      state = state * 1664525u + 1013904223u;
      return (state >> 8) / double(1u << 24) - 0.5;
    };
    for (auto& r : pos) r += 0.009 * Vec3(rnd(), dim == 3 ? rnd() : 0.0, rnd());
    sim->step();
    const auto& list = sim->resources().get<systems::NeighbourList>();
    const auto c = check_list(list, sim->store().column<Position>(), 3 * n * 0.01 + 2 * list.cutoff);
    CHECK(c.missing == 0);
    CHECK(c.too_far == 0);
    CHECK(c.pairs > 1000);
    CHECK(c.near_cutoff > 50);  // the test sees pairs at the edge, where rounding could bite
  }
}

TEST_CASE("CellList.a_block_packed_denser_than_the_lattice_grows_the_rooms_and_still_lists_every_pair") {
  // Each chunk of rows starts with room for twice a lattice row's pairs (PairRowLayout). A
  // block squeezed to a quarter of its size (64x the density in 3D, 16x in 2D) overflows it: the
  // rooms must grow and the list must still be complete and exact, and packed per chunk (its
  // entries no more than the rooms hold).
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const int n = dim == 2 ? 32 : 9;  // 2D: enough rows that a squeezed row holds more than the block
    auto lattice = floe_test::load_text(block_scene(dim, n, R"("mps/time_step", "neighbour/cell_list")"));
    lattice->step();
    const std::size_t room = lattice->resources().get<systems::NeighbourList>().chunk_capacity;
    auto sim = floe_test::load_text(block_scene(dim, n, R"("mps/time_step", "neighbour/cell_list")"));
    auto& pos = sim->store().column<Position>();
    Vec3 centre = Vec3::Zero();
    for (const auto& r : pos) centre += r;
    centre /= static_cast<double>(pos.size());
    for (auto& r : pos) r = centre + 0.25 * (r - centre);
    sim->step();
    const auto& list = sim->resources().get<systems::NeighbourList>();
    CHECK(list.chunk_capacity > room);
    const auto c = check_list(list, sim->store().column<Position>(), 3 * n * 0.01 + 2 * list.cutoff);
    CHECK(c.missing == 0);
    CHECK(c.too_far == 0);
    CHECK(c.pairs > 10000);
    std::size_t held = 0;
    for (std::size_t i = 0; i < list.rows(); ++i) held += list.end(i) - list.begin(i);
    CHECK(held == list.entries);
    CHECK(list.entries <= list.reserved());
  }
}

TEST_CASE("Prediction.viscous_laplacian_is_exact_on_quadratic_fields") {
  // <lap u> = 2d / (lambda n0) sum (u_j - u_i) w_ij is exact for quadratics on a full lattice.
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const int n = dim == 2 ? 14 : 9;
    auto sim = floe_test::load_text(block_scene(dim, n, R"("mps/time_step", "neighbour/cell_list", "mps/prediction")", 1.0));
    auto& pos = sim->store().column<Position>();
    auto& vel = sim->store().column<Velocity>();
    // u = (x^2 + 3 z^2, 0, x z + y^2): lap u = (2 + 6, 0, 0 + 2 [3D only]).
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const Vec3& r = pos[i];
      vel[i] = Vec3(r.x() * r.x() + 3 * r.z() * r.z(), 0.0, r.x() * r.z() + (dim == 3 ? r.y() * r.y() : 0.0));
    }
    const Vec3 expected(8.0, 0.0, dim == 3 ? 2.0 : 0.0);
    sim->step();
    // Positions moved by dt u (tiny); the acceleration was taken before the move.
    const auto& acc = sim->store().column<systems::ExplicitAcceleration>();
    const auto& moved = sim->store().column<Position>();
    int checked = 0;
    for (std::size_t i = 0; i < moved.size(); ++i) {
      if (!interior(moved[i], n * 0.01, 0.0215, dim)) continue;
      CHECK((acc[i] - expected).norm() < 1e-9);
      ++checked;
    }
    CHECK(checked > 10);
  }
}

namespace {
struct Cloud {
  std::vector<Vec3> pos;
  systems::Interactions inter;
};

/// A jittered 2D or 3D lattice with all pairs within r_e, by brute force.
Cloud jittered_cloud(int dim, int n, double l0, double jitter, const Kernel& k) {
  Cloud c;
  unsigned state = 12345u;
  auto rnd = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 24) - 0.5;
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < (dim == 3 ? n : 1); ++j)
      for (int m = 0; m < n; ++m)
        c.pos.emplace_back((i + jitter * rnd()) * l0, dim == 3 ? (j + jitter * rnd()) * l0 : 0.0, (m + jitter * rnd()) * l0);
  const std::size_t N = c.pos.size();
  std::vector<std::vector<std::pair<Index, double>>> rows(N);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) {
      const double r = (c.pos[j] - c.pos[i]).norm();
      if (j != i && r < k.re) rows[i].emplace_back(static_cast<Index>(j), k.weight(r));
    }
  // The chunked layout of the list (PairRowLayout): room for the fullest chunk.
  constexpr std::size_t K = systems::PairRowLayout::kRowsPerChunk;
  auto& in = c.inter;
  in.offsets.resize(N), in.count.resize(N);
  in.chunk_capacity = 1;
  for (std::size_t b = 0; b < N; b += K) {
    std::size_t held = 0;
    for (std::size_t i = b; i < std::min(N, b + K); ++i) held += rows[i].size();
    in.chunk_capacity = std::max(in.chunk_capacity, held);
  }
  engine::reallocate_uninitialised(in.index, in.reserved());
  engine::reallocate_uninitialised(in.weight, in.reserved());
  for (std::size_t i = 0; i < N; ++i) {
    in.offsets[i] = i % K == 0 ? in.chunk_base(i / K) : in.end(i - 1);
    in.count[i] = static_cast<Index>(rows[i].size());
    for (std::size_t m = 0; m < rows[i].size(); ++m)
      in.index[in.offsets[i] + m] = rows[i][m].first, in.weight[in.offsets[i] + m] = rows[i][m].second;
    in.entries += rows[i].size();
  }
  return c;
}
}  // namespace

TEST_CASE("PressureGradient.corrected_gradient_is_exact_on_linear_fields_and_zero_on_constants") {
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const double l0 = 0.01;
    const Kernel k = Kernel::on_lattice(dim, l0, 2.1 * l0);
    const int n = dim == 2 ? 9 : 7;
    const Cloud c = jittered_cloud(dim, n, l0, 0.4, k);
    const Vec3 b(3.0, dim == 3 ? -1.5 : 0.0, -2.0);
    std::vector<double> linear, constant;
    for (const auto& r : c.pos) linear.push_back(5.0 + b.dot(r)), constant.push_back(7.0);
    const IndexRange all{0, static_cast<Index>(c.pos.size())}, none{0, 0};
    const std::size_t centre = c.pos.size() / 2;
    const Vec3 g = systems::mps::CorrectedPressureGradient::gradient(centre, c.pos, linear, c.inter, all, none, dim, k.n0, l0, false);
    CHECK((g - b).norm() < 1e-9 * b.norm());
    // The uncorrected MPS gradient is not exact on this irregular cloud: the test can tell.
    Vec3 plain = Vec3::Zero();
    for (std::size_t q = c.inter.begin(centre); q < c.inter.end(centre); ++q) {
      const Vec3 rij = c.pos[static_cast<std::size_t>(c.inter.index[q])] - c.pos[centre];
      plain += (linear[static_cast<std::size_t>(c.inter.index[q])] - linear[centre]) / rij.squaredNorm() * rij * c.inter.weight[q];
    }
    plain *= dim / k.n0;
    CHECK((plain - b).norm() > 1e-3 * b.norm());
    // Gradient of a constant is zero, with and without the minimum-pressure stabiliser.
    for (bool stabilise : {false, true}) {
      const Vec3 z = systems::mps::CorrectedPressureGradient::gradient(centre, c.pos, constant, c.inter, all, none, dim, k.n0, l0, stabilise);
      CHECK(z.norm() < 1e-10);
    }
  }
}

// Two particles on the same spot (a collision the collision model missed, or a bad initial
// lattice): the kernel clamps r at 1e-3 l0, and the gradient's 1/|r_ij|^2 must be clamped the
// same way, else the pair gives 0/0 = NaN, which spreads through the correction to the whole
// run. Coincident particles have no direction between them: their pair adds nothing, and the
// gradient of a linear field stays the field's (the other neighbours still span the space).
TEST_CASE("PressureGradient.coincident_particles_give_a_finite_gradient_in_both_forms") {
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const double l0 = 0.01;
    const Kernel k = Kernel::on_lattice(dim, l0, 2.1 * l0);
    const int n = dim == 2 ? 9 : 7;
    Cloud c = jittered_cloud(dim, n, l0, 0.0, k);
    const std::size_t centre = c.pos.size() / 2;
    // Move the centre's first neighbour onto it; its weight becomes the kernel's clamped value.
    const std::size_t first = c.inter.begin(centre);
    const auto j = static_cast<std::size_t>(c.inter.index[first]);
    c.pos[j] = c.pos[centre];
    c.inter.weight[first] = k.weight(0.0);
    REQUIRE(std::isfinite(c.inter.weight[first]));
    const Vec3 b(3.0, dim == 3 ? -1.5 : 0.0, -2.0);
    std::vector<double> linear;
    for (const auto& r : c.pos) linear.push_back(5.0 + b.dot(r));
    const IndexRange all{0, static_cast<Index>(c.pos.size())}, none{0, 0};
    for (bool stabilise : {false, true}) {
      const Vec3 g = systems::mps::CorrectedPressureGradient::gradient(centre, c.pos, linear, c.inter, all, none, dim, k.n0, l0, stabilise);
      CAPTURE(stabilise);
      CHECK(g.allFinite());
      if (!stabilise) CHECK((g - b).norm() < 1e-9 * b.norm());
    }
    const Vec3 pair = systems::mps::CorrectedPressureGradient::conservative_pair(linear[centre], linear[j], true, c.pos[j] - c.pos[centre],
                                                                          c.inter.weight[first], l0);
    CHECK(pair.allFinite());
    CHECK(pair.norm() == 0.0);
  }
}
