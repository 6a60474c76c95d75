// SPDX-License-Identifier: MIT
// The AMG preconditioner must be symmetric positive definite (else CG is not valid) and must
// actually precondition: on a 3D Poisson problem the V-cycle alone has to contract the error.
#include "systems/common/aggregation_amg.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

using systems::common::AggregationAmg;
using systems::common::Index;

namespace {
struct Poisson {
  std::vector<std::size_t> row_start{0};
  std::vector<Index> cols;
  std::vector<double> vals, diag;
  std::vector<std::array<std::int32_t, 3>> cell;
  /// 7-point Laplacian on an n^3 grid with Dirichlet boundaries, + a small shift c.
  explicit Poisson(int n, double c = 1e-3) {
    auto id = [n](int i, int j, int k) { return static_cast<Index>((k * n + j) * n + i); };
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          diag.push_back(6.0 + c);
          const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
          for (const auto& q : nb)
            if (q[0] >= 0 && q[0] < n && q[1] >= 0 && q[1] < n && q[2] >= 0 && q[2] < n) cols.push_back(id(q[0], q[1], q[2])), vals.push_back(-1.0);
          row_start.push_back(cols.size());
          cell.push_back({i / 2, j / 2, k / 2});
        }
  }
  std::vector<double> apply(const std::vector<double>& x) const {
    std::vector<double> y(x.size());
    for (std::size_t r = 0; r < x.size(); ++r) {
      y[r] = diag[r] * x[r];
      for (std::size_t q = row_start[r]; q < row_start[r + 1]; ++q) y[r] += vals[q] * x[static_cast<std::size_t>(cols[q])];
    }
    return y;
  }
};

std::vector<double> random_vector(std::size_t n, unsigned seed) {
  std::vector<double> v(n);
  for (auto& x : v) seed = seed * 1664525u + 1013904223u, x = (seed >> 8) / double(1u << 24) - 0.5;
  return v;
}
double dot(const std::vector<double>& a, const std::vector<double>& b) { return std::inner_product(a.begin(), a.end(), b.begin(), 0.0); }
}  // namespace

TEST_CASE("AggregationAmg.is_a_symmetric_positive_definite_preconditioner") {
  const Poisson p(20);
  AggregationAmg amg;
  amg.setup(p.row_start, p.cols, p.vals, p.diag, p.cell, {});
  CHECK(amg.levels() >= 3);
  const auto x = random_vector(p.diag.size(), 1), y = random_vector(p.diag.size(), 2);
  std::vector<double> mx(x.size()), my(y.size());
  amg.apply(x, mx);
  amg.apply(y, my);
  // Symmetric to the rounding of the cycle's single precision (2^-24 = 6e-8 per operation,
  // some hundred operations deep): a cycle that is not symmetric (unequal pre- and post-
  // smoothing, a prolongation that is not the restriction's transpose) is off by ~1e-1.
  MESSAGE("relative asymmetry " << std::abs(dot(mx, y) - dot(x, my)) / std::abs(dot(x, my)));
  CHECK(dot(mx, y) == doctest::Approx(dot(x, my)).epsilon(1e-5));  // symmetric
  CHECK(dot(mx, x) > 0.0);                                          // positive
  CHECK(dot(my, y) > 0.0);
}

TEST_CASE("AggregationAmg.v_cycle_iteration_contracts_the_error_of_a_3d_poisson_problem") {
  // Stationary iteration x <- x + M^{-1}(b - A x): each sweep must cut the A-norm error by a
  // factor well below 1 independent of the smooth/rough content; Jacobi alone gives ~0.99 here.
  const Poisson p(24);
  AggregationAmg amg;
  amg.setup(p.row_start, p.cols, p.vals, p.diag, p.cell, {});
  const auto exact = random_vector(p.diag.size(), 3);
  const auto b = p.apply(exact);
  std::vector<double> x(b.size(), 0.0), z(b.size());
  auto error_norm = [&] {
    std::vector<double> e(x.size());
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = x[i] - exact[i];
    return std::sqrt(dot(e, p.apply(e)));
  };
  const double e0 = error_norm();
  for (int it = 0; it < 10; ++it) {
    auto r = p.apply(x);
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = b[i] - r[i];
    amg.apply(r, z);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] += z[i];
  }
  const double factor = std::pow(error_norm() / e0, 0.1);
  MESSAGE("mean error contraction per V-cycle: " << factor);
  CHECK(factor < 0.6);
}
