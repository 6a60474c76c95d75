// SPDX-License-Identifier: MIT
#include "systems/common/aggregation_amg.hpp"

#include "systems/common/parallel.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <limits>

namespace systems::common {

void AggregationAmg::setup(std::span<const std::size_t> row_start, std::span<const Index> cols,
                           std::span<const double> vals, std::span<const double> diag,
                           std::span<const std::array<std::int32_t, 3>> cell, const Options& options) {
  options_ = options;
  if (levels_.empty()) levels_.resize(1);
  Level& l0 = levels_[0];
  l0.n = static_cast<Index>(diag.size());
  l0.row_start = row_start, l0.cols = cols;
  l0.vals.resize(vals.size());
  l0.diag.resize(diag.size());
  parallel_range(0, static_cast<Index>(diag.size()), [&](Index i) {
    const auto si = as_size(i);
    l0.diag[si] = static_cast<float>(diag[si]);
    for (std::size_t q = row_start[si]; q < row_start[si + 1]; ++q) l0.vals[q] = static_cast<float>(vals[q]);
  });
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
    l.inv_diag.resize(as_size(l.n));
    for (Index i = 0; i < l.n; ++i) l.inv_diag[as_size(i)] = 1.0f / l.diag[as_size(i)];
    l.b.resize(as_size(l.n)), l.x.resize(as_size(l.n)), l.r.resize(as_size(l.n));
  }
  // Exact solve on the coarsest level.
  const Level& c = levels_.back();
  coarse_dense_.setZero(c.n, c.n);
  for (Index i = 0; i < c.n; ++i) {
    coarse_dense_(i, i) = c.diag[as_size(i)];
    for (std::size_t q = c.row_start[as_size(i)]; q < c.row_start[as_size(i) + 1]; ++q)
      coarse_dense_(i, c.cols[q]) += c.vals[q];
  }
  coarse_llt_.compute(coarse_dense_);
  coarse_ok_ = coarse_llt_.info() == Eigen::Success;
}

void AggregationAmg::aggregate(Level& fine, Level& coarse) {
  const auto n = as_size(fine.n);
  std::array<std::int32_t, 3> lo{std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
                                 std::numeric_limits<std::int32_t>::max()};
  std::array<std::int32_t, 3> hi{std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min(),
                                 std::numeric_limits<std::int32_t>::min()};
  for (const auto& c : fine.cell)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  const std::int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  // A dense map from cell to aggregate number, in order of first appearance (deterministic).
  key_.assign(as_size(nx * ny * nz), -1);
  fine.aggregate.resize(n);
  coarse.cell.clear();
  Index next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = fine.cell[i];
    auto& slot = key_[as_size(((c[2] - lo[2]) * ny + (c[1] - lo[1])) * nx + (c[0] - lo[0]))];
    if (slot < 0) {
      slot = next++;
      coarse.cell.push_back(c);
    }
    fine.aggregate[i] = static_cast<Index>(slot);
  }
  coarse.n = next;
  // Members of each aggregate (counting sort, stable).
  fine.member_start.assign(as_size(next) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++fine.member_start[as_size(fine.aggregate[i]) + 1];
  for (Index a = 0; a < next; ++a) fine.member_start[as_size(a) + 1] += fine.member_start[as_size(a)];
  fine.members.resize(n);
  order_.resize(as_size(next));
  for (Index a = 0; a < next; ++a) order_[as_size(a)] = static_cast<Index>(fine.member_start[as_size(a)]);
  for (std::size_t i = 0; i < n; ++i) fine.members[as_size(order_[as_size(fine.aggregate[i])]++)] = static_cast<Index>(i);
}

void AggregationAmg::galerkin(Level& fine, Level& coarse) {
  // Two products, each in two passes (count, fill) with one marker array per thread:
  //   AP(i, J)  = sum over j in J of A(i, j)   (the diagonal included), kept for the V-cycle;
  //   A_c(I, J) = sum over i in I of AP(i, J).
  // The sums are formed in double and stored in float (A_c from the float AP: its rounding,
  // 6e-8, is that of the whole cycle).
  const Index nc = coarse.n, nf = fine.n;
  oneapi::tbb::enumerable_thread_specific<std::vector<Index>> markers([nc] { return std::vector<Index>(as_size(nc), -1); });
  oneapi::tbb::enumerable_thread_specific<std::vector<std::size_t>> slots([nc] { return std::vector<std::size_t>(as_size(nc), 0); });
  auto prefix = [](std::vector<std::size_t>& start, const std::vector<Index>& count) {
    start.resize(count.size() + 1);
    start[0] = 0;
    for (std::size_t i = 0; i < count.size(); ++i) start[i + 1] = start[i] + as_size(count[i]);
  };
  // AP, in one pass. Its rows come in fixed chunks of kApRows; chunk c owns entries
  // [c capacity, (c + 1) capacity) and packs its rows from the start (row i holds at most its
  // row of A plus the diagonal), so no count pass is needed to place them: the arrays are
  // address space (engine/store/uninitialised.hpp), and only the entries written become memory.
  // The room is kept between setups while the longest row fits, so its pages stay mapped.
  constexpr Index kApRows = 512;
  const Index chunks = (nf + kApRows - 1) / kApRows;
  std::size_t longest = 0;
  for (Index i = 0; i < nf; ++i)
    longest = std::max(longest, fine.row_start[as_size(i) + 1] - fine.row_start[as_size(i)]);
  const std::size_t need = as_size(kApRows) * (longest + 1);
  if (need > fine.ap_chunk_capacity) fine.ap_chunk_capacity = need + need / 4;
  const std::size_t capacity = fine.ap_chunk_capacity;
  engine::reallocate_uninitialised(fine.ap_cols, as_size(chunks) * capacity);
  engine::reallocate_uninitialised(fine.ap_vals, as_size(chunks) * capacity);
  fine.ap_offset.resize(as_size(nf));
  fine.ap_count.resize(as_size(nf));
  oneapi::tbb::enumerable_thread_specific<std::vector<double>> row_sums;  // one row of AP, in double
  std::atomic<std::size_t> ap_total{0};
  oneapi::tbb::parallel_for(Index{0}, chunks, [&](Index c) {
    auto& mark = markers.local();
    auto& slot = slots.local();
    auto& acc = row_sums.local();
    if (acc.size() < longest + 1) acc.resize(longest + 1);
    const std::size_t base = as_size(c) * capacity;
    std::size_t first = base;
    for (Index i = c * kApRows; i < std::min(nf, (c + 1) * kApRows); ++i) {
      const auto si = as_size(i);
      std::size_t out = 0;
      const Index own = fine.aggregate[si];
      mark[as_size(own)] = i, slot[as_size(own)] = out;
      fine.ap_cols[first + out] = own, acc[out] = fine.diag[si], ++out;
      for (std::size_t q = fine.row_start[si]; q < fine.row_start[si + 1]; ++q) {
        const Index J = fine.aggregate[as_size(fine.cols[q])];
        if (mark[as_size(J)] != i) {
          mark[as_size(J)] = i, slot[as_size(J)] = out;
          fine.ap_cols[first + out] = J, acc[out] = fine.vals[q], ++out;
        } else {
          acc[slot[as_size(J)]] += fine.vals[q];
        }
      }
      for (std::size_t q = 0; q < out; ++q) fine.ap_vals[first + q] = static_cast<float>(acc[q]);
      fine.ap_offset[si] = first;
      fine.ap_count[si] = static_cast<Index>(out);
      first += out;
    }
    ap_total.fetch_add(first - base, std::memory_order_relaxed);
  });
  fine.ap_total = ap_total.load();
  // A_c = P^T AP.
  for (auto& m : markers) std::fill(m.begin(), m.end(), -1);
  count_.resize(as_size(nc));
  coarse.diag.assign(as_size(nc), 0.0f);
  parallel_range(0, nc, [&](Index I) {
    auto& mark = markers.local();
    Index c = 0;
    double d = 0.0;
    for (std::size_t m = fine.member_start[as_size(I)]; m < fine.member_start[as_size(I) + 1]; ++m) {
      const auto i = as_size(fine.members[m]);
      for (std::size_t q = fine.ap_offset[i]; q < fine.ap_offset[i] + as_size(fine.ap_count[i]); ++q) {
        const Index J = fine.ap_cols[q];
        if (J == I) {
          d += fine.ap_vals[q];
        } else if (mark[as_size(J)] != I) {
          mark[as_size(J)] = I;
          ++c;
        }
      }
    }
    count_[as_size(I)] = c;
    coarse.diag[as_size(I)] = static_cast<float>(d);
  });
  prefix(coarse.row_start_own, count_);
  coarse.cols_own.resize(coarse.row_start_own.back());
  coarse.vals.resize(coarse.row_start_own.back());
  sums_.resize(coarse.row_start_own.back());
  for (auto& m : markers) std::fill(m.begin(), m.end(), -1);
  parallel_range(0, nc, [&](Index I) {
    auto& mark = markers.local();
    auto& slot = slots.local();
    std::size_t out = coarse.row_start_own[as_size(I)];
    for (std::size_t m = fine.member_start[as_size(I)]; m < fine.member_start[as_size(I) + 1]; ++m) {
      const auto i = as_size(fine.members[m]);
      for (std::size_t q = fine.ap_offset[i]; q < fine.ap_offset[i] + as_size(fine.ap_count[i]); ++q) {
        const Index J = fine.ap_cols[q];
        if (J == I) continue;
        if (mark[as_size(J)] != I) {
          mark[as_size(J)] = I, slot[as_size(J)] = out;
          coarse.cols_own[out] = J, sums_[out] = fine.ap_vals[q], ++out;
        } else {
          sums_[slot[as_size(J)]] += fine.ap_vals[q];
        }
      }
    }
    for (std::size_t q = coarse.row_start_own[as_size(I)]; q < out; ++q) coarse.vals[q] = static_cast<float>(sums_[q]);
  });
  coarse.row_start = coarse.row_start_own, coarse.cols = coarse.cols_own;
}

void AggregationAmg::residual(const Level& l, std::span<float> out) const {
  parallel_range(0, l.n, [&](Index i) {
    const auto si = as_size(i);
    float s = l.b[si] - l.diag[si] * l.x[si];
    for (std::size_t q = l.row_start[si]; q < l.row_start[si + 1]; ++q) s -= l.vals[q] * l.x[as_size(l.cols[q])];
    out[si] = s;
  });
}

double AggregationAmg::cycle(std::size_t k, std::span<const double> in, std::span<double> out) {
  Level& l = levels_[k];
  const bool top = !in.empty();  // level 0: b comes from the caller's r, x goes to its z
  const auto n = as_size(l.n);
  if (k + 1 == levels_.size()) {
    if (top)
      for (std::size_t i = 0; i < n; ++i) l.b[i] = static_cast<float>(in[i]);
    if (coarse_ok_) {
      const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXf>(l.b.data(), l.n).cast<double>();
      Eigen::Map<Eigen::VectorXf>(l.x.data(), l.n) = coarse_llt_.solve(b).cast<float>();
    } else {
      for (std::size_t i = 0; i < n; ++i) l.x[i] = l.b[i] * l.inv_diag[i];
    }
    double rz = 0.0;
    if (top)
      for (std::size_t i = 0; i < n; ++i) out[i] = l.x[i], rz += in[i] * out[i];
    return rz;
  }
  const float w = static_cast<float>(options_.jacobi_weight);
  const float oc = static_cast<float>(options_.over_correction);
  // Pre-smoothing from x = 0 (at level 0 the caller's residual is converted in the same pass).
  parallel_range(0, l.n, [&](Index i) {
    const auto si = as_size(i);
    if (top) l.b[si] = static_cast<float>(in[si]);
    l.x[si] = w * l.inv_diag[si] * l.b[si];
  });
  for (int s = 1; s < options_.sweeps; ++s) {
    residual(l, l.r);
    parallel_range(0, l.n, [&](Index i) { l.x[as_size(i)] += w * l.inv_diag[as_size(i)] * l.r[as_size(i)]; });
  }
  // Restrict the residual (computed in row order: the rows of one aggregate are scattered
  // through memory, and a pass in aggregate order measured slower).
  residual(l, l.r);
  Level& c = levels_[k + 1];
  parallel_range(0, c.n, [&](Index I) {
    float sum = 0.0f;
    for (std::size_t m = l.member_start[as_size(I)]; m < l.member_start[as_size(I) + 1]; ++m)
      sum += l.r[as_size(l.members[m])];
    c.b[as_size(I)] = sum;
  });
  cycle(k + 1, {}, {});
  // The coarse correction x += oc P x_c and the first post-smoothing sweep in one pass: that
  // sweep's residual is b - A (x + oc P x_c) = r - oc (AP) x_c, and AP has about half the
  // entries of A per row. Further sweeps (the same number as before: the cycle stays
  // symmetric) take the full residual.
  auto correct_and_smooth = [&](std::size_t i) {
    float t = 0.0f;
    for (std::size_t q = l.ap_offset[i]; q < l.ap_offset[i] + as_size(l.ap_count[i]); ++q)
      t += l.ap_vals[q] * c.x[as_size(l.ap_cols[q])];
    const float r = l.r[i] - oc * t;
    l.r[i] = r;
    return l.x[i] + oc * c.x[as_size(l.aggregate[i])] + w * l.inv_diag[i] * r;
  };
  if (top && options_.sweeps == 1)  // the usual case: write z and reduce r.z in the same pass
    return parallel_sum(0, l.n, [&](Index i) {
      const auto si = as_size(i);
      out[si] = correct_and_smooth(si);
      return in[si] * out[si];
    });
  parallel_range(0, l.n, [&](Index i) { l.x[as_size(i)] = correct_and_smooth(as_size(i)); });
  for (int s = 1; s < options_.sweeps; ++s) {
    residual(l, l.r);
    parallel_range(0, l.n, [&](Index i) { l.x[as_size(i)] += w * l.inv_diag[as_size(i)] * l.r[as_size(i)]; });
  }
  if (!top) return 0.0;
  return parallel_sum(0, l.n, [&](Index i) {
    const auto si = as_size(i);
    out[si] = l.x[si];
    return in[si] * out[si];
  });
}

double AggregationAmg::apply(std::span<const double> r, std::span<double> z) { return cycle(0, r, z); }

}  // namespace systems::common
