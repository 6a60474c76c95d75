// SPDX-License-Identifier: MIT
#include "systems/mps/aggregation_amg.hpp"

#include "systems/mps/parallel.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <limits>

namespace systems::mps {

void AggregationAmg::setup(std::span<const std::size_t> row_start, std::span<const Index> cols,
                           std::span<const double> vals, std::span<const double> diag,
                           std::span<const std::array<std::int32_t, 3>> cell, const Options& options) {
  options_ = options;
  if (levels_.empty()) levels_.resize(1);
  Level& l0 = levels_[0];
  l0.n = static_cast<Index>(diag.size());
  l0.row_start = row_start, l0.cols = cols, l0.vals = vals, l0.diag = diag;
  l0.cell.assign(cell.begin(), cell.end());
  std::size_t k = 0;
  bool first = true;
  while (levels_[k].n > options_.coarsest) {
    if (levels_.size() <= k + 1) levels_.emplace_back();
    Level& fine = levels_[k];
    Level& coarse = levels_[k + 1];
    // Level 0 rows come with cells of side 2 l0 already; later levels merge 2 x 2 x 2 cells.
    for (auto& c : fine.cell)
      if (!first) c = {c[0] >> 1, c[1] >> 1, c[2] >> 1};
    first = false;
    aggregate(fine, coarse);
    if (coarse.n >= fine.n) break;  // nothing merges any more: stop here
    galerkin(fine, coarse);
    ++k;
  }
  levels_.resize(k + 1);
  for (auto& l : levels_) {
    l.inv_diag.resize(static_cast<std::size_t>(l.n));
    for (Index i = 0; i < l.n; ++i) l.inv_diag[static_cast<std::size_t>(i)] = 1.0 / l.diag[static_cast<std::size_t>(i)];
    l.b.resize(static_cast<std::size_t>(l.n)), l.x.resize(static_cast<std::size_t>(l.n)), l.r.resize(static_cast<std::size_t>(l.n));
  }
  // Exact solve on the coarsest level.
  const Level& c = levels_.back();
  coarse_dense_.setZero(c.n, c.n);
  for (Index i = 0; i < c.n; ++i) {
    coarse_dense_(i, i) = c.diag[static_cast<std::size_t>(i)];
    for (std::size_t q = c.row_start[static_cast<std::size_t>(i)]; q < c.row_start[static_cast<std::size_t>(i) + 1]; ++q)
      coarse_dense_(i, c.cols[q]) += c.vals[q];
  }
  coarse_llt_.compute(coarse_dense_);
  coarse_ok_ = coarse_llt_.info() == Eigen::Success;
}

void AggregationAmg::aggregate(Level& fine, Level& coarse) {
  const auto n = static_cast<std::size_t>(fine.n);
  std::array<std::int32_t, 3> lo{std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
                                 std::numeric_limits<std::int32_t>::max()};
  std::array<std::int32_t, 3> hi{std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min(),
                                 std::numeric_limits<std::int32_t>::min()};
  for (const auto& c : fine.cell)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  const std::int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  // A dense map from cell to aggregate number, in order of first appearance (deterministic).
  key_.assign(static_cast<std::size_t>(nx * ny * nz), -1);
  fine.aggregate.resize(n);
  coarse.cell.clear();
  Index next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = fine.cell[i];
    auto& slot = key_[static_cast<std::size_t>(((c[2] - lo[2]) * ny + (c[1] - lo[1])) * nx + (c[0] - lo[0]))];
    if (slot < 0) {
      slot = next++;
      coarse.cell.push_back(c);
    }
    fine.aggregate[i] = static_cast<Index>(slot);
  }
  coarse.n = next;
  // Members of each aggregate (counting sort, stable).
  fine.member_start.assign(static_cast<std::size_t>(next) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++fine.member_start[static_cast<std::size_t>(fine.aggregate[i]) + 1];
  for (Index a = 0; a < next; ++a) fine.member_start[static_cast<std::size_t>(a) + 1] += fine.member_start[static_cast<std::size_t>(a)];
  fine.members.resize(n);
  order_.resize(static_cast<std::size_t>(next));
  for (Index a = 0; a < next; ++a) order_[static_cast<std::size_t>(a)] = static_cast<Index>(fine.member_start[static_cast<std::size_t>(a)]);
  for (std::size_t i = 0; i < n; ++i) fine.members[static_cast<std::size_t>(order_[static_cast<std::size_t>(fine.aggregate[i])]++)] = static_cast<Index>(i);
}

void AggregationAmg::galerkin(const Level& fine, Level& coarse) {
  // A_c(I, J) = sum over i in I, j in J of A(i, j): two passes (count, fill) with one marker
  // array per thread.
  const Index nc = coarse.n;
  oneapi::tbb::enumerable_thread_specific<std::vector<Index>> markers([nc] { return std::vector<Index>(static_cast<std::size_t>(nc), -1); });
  std::vector<Index> count(static_cast<std::size_t>(nc));
  coarse.diag_own.assign(static_cast<std::size_t>(nc), 0.0);
  parallel_range(0, nc, [&](Index I) {
    auto& mark = markers.local();
    Index c = 0;
    double d = 0.0;
    for (std::size_t m = fine.member_start[static_cast<std::size_t>(I)]; m < fine.member_start[static_cast<std::size_t>(I) + 1]; ++m) {
      const auto i = static_cast<std::size_t>(fine.members[m]);
      d += fine.diag[i];
      for (std::size_t q = fine.row_start[i]; q < fine.row_start[i + 1]; ++q) {
        const Index J = fine.aggregate[static_cast<std::size_t>(fine.cols[q])];
        if (J == I) {
          d += fine.vals[q];
        } else if (mark[static_cast<std::size_t>(J)] != I) {
          mark[static_cast<std::size_t>(J)] = I;
          ++c;
        }
      }
    }
    count[static_cast<std::size_t>(I)] = c;
    coarse.diag_own[static_cast<std::size_t>(I)] = d;
  });
  coarse.row_start_own.resize(static_cast<std::size_t>(nc) + 1);
  coarse.row_start_own[0] = 0;
  for (Index I = 0; I < nc; ++I)
    coarse.row_start_own[static_cast<std::size_t>(I) + 1] = coarse.row_start_own[static_cast<std::size_t>(I)] + static_cast<std::size_t>(count[static_cast<std::size_t>(I)]);
  coarse.cols_own.resize(coarse.row_start_own.back());
  coarse.vals_own.resize(coarse.row_start_own.back());
  for (auto& m : markers) std::fill(m.begin(), m.end(), -1);
  oneapi::tbb::enumerable_thread_specific<std::vector<std::size_t>> slots([nc] { return std::vector<std::size_t>(static_cast<std::size_t>(nc), 0); });
  parallel_range(0, nc, [&](Index I) {
    auto& mark = markers.local();
    auto& slot = slots.local();
    std::size_t out = coarse.row_start_own[static_cast<std::size_t>(I)];
    for (std::size_t m = fine.member_start[static_cast<std::size_t>(I)]; m < fine.member_start[static_cast<std::size_t>(I) + 1]; ++m) {
      const auto i = static_cast<std::size_t>(fine.members[m]);
      for (std::size_t q = fine.row_start[i]; q < fine.row_start[i + 1]; ++q) {
        const Index J = fine.aggregate[static_cast<std::size_t>(fine.cols[q])];
        if (J == I) continue;
        if (mark[static_cast<std::size_t>(J)] != I) {
          mark[static_cast<std::size_t>(J)] = I;
          slot[static_cast<std::size_t>(J)] = out;
          coarse.cols_own[out] = J;
          coarse.vals_own[out] = fine.vals[q];
          ++out;
        } else {
          coarse.vals_own[slot[static_cast<std::size_t>(J)]] += fine.vals[q];
        }
      }
    }
  });
  coarse.row_start = coarse.row_start_own, coarse.cols = coarse.cols_own, coarse.vals = coarse.vals_own,
  coarse.diag = coarse.diag_own;
}

void AggregationAmg::residual(const Level& l, std::span<double> out) const {
  parallel_range(0, l.n, [&](Index i) {
    const auto si = static_cast<std::size_t>(i);
    double s = l.b[si] - l.diag[si] * l.x[si];
    for (std::size_t q = l.row_start[si]; q < l.row_start[si + 1]; ++q) s -= l.vals[q] * l.x[static_cast<std::size_t>(l.cols[q])];
    out[si] = s;
  });
}

void AggregationAmg::cycle(std::size_t k) {
  Level& l = levels_[k];
  if (k + 1 == levels_.size()) {
    if (coarse_ok_) {
      Eigen::Map<const Eigen::VectorXd> b(l.b.data(), l.n);
      Eigen::Map<Eigen::VectorXd>(l.x.data(), l.n) = coarse_llt_.solve(b);
    } else {
      for (Index i = 0; i < l.n; ++i) l.x[static_cast<std::size_t>(i)] = l.b[static_cast<std::size_t>(i)] * l.inv_diag[static_cast<std::size_t>(i)];
    }
    return;
  }
  const double w = options_.jacobi_weight;
  // Pre-smoothing from x = 0.
  parallel_range(0, l.n, [&](Index i) { l.x[static_cast<std::size_t>(i)] = w * l.inv_diag[static_cast<std::size_t>(i)] * l.b[static_cast<std::size_t>(i)]; });
  for (int s = 1; s < options_.sweeps; ++s) {
    residual(l, l.r);
    parallel_range(0, l.n, [&](Index i) { l.x[static_cast<std::size_t>(i)] += w * l.inv_diag[static_cast<std::size_t>(i)] * l.r[static_cast<std::size_t>(i)]; });
  }
  // Restrict the residual, correct from the coarse level.
  residual(l, l.r);
  Level& c = levels_[k + 1];
  parallel_range(0, c.n, [&](Index I) {
    double s = 0.0;
    for (std::size_t m = l.member_start[static_cast<std::size_t>(I)]; m < l.member_start[static_cast<std::size_t>(I) + 1]; ++m)
      s += l.r[static_cast<std::size_t>(l.members[m])];
    c.b[static_cast<std::size_t>(I)] = s;
  });
  cycle(k + 1);
  const double oc = options_.over_correction;
  parallel_range(0, l.n, [&](Index i) {
    l.x[static_cast<std::size_t>(i)] += oc * c.x[static_cast<std::size_t>(l.aggregate[static_cast<std::size_t>(i)])];
  });
  // Post-smoothing (the same sweeps: the cycle stays symmetric).
  for (int s = 0; s < options_.sweeps; ++s) {
    residual(l, l.r);
    parallel_range(0, l.n, [&](Index i) { l.x[static_cast<std::size_t>(i)] += w * l.inv_diag[static_cast<std::size_t>(i)] * l.r[static_cast<std::size_t>(i)]; });
  }
}

void AggregationAmg::apply(std::span<const double> r, std::span<double> z) {
  Level& l0 = levels_[0];
  std::copy(r.begin(), r.end(), l0.b.begin());
  cycle(0);
  std::copy(l0.x.begin(), l0.x.end(), z.begin());
}

}  // namespace systems::mps
