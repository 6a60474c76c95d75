// SPDX-License-Identifier: MIT
#pragma once
/// @file Reductions of keyed records over the ranks of a decomposed run, with the same bits on
/// every rank: each rank gathers every rank's records (StepContext::all_gather, rank order) and
/// folds them itself, in that order. Used where the ranks must stay in lockstep on what they
/// compute from the result (a body's force, the number of pairs of a contact patch): MPI's own
/// all-reduce leaves the summation order to the library.
#include "engine/system/system.hpp"

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <span>
#include <vector>

namespace systems::common {

/// `records`: this rank's records of `width` doubles each, the first an integer-valued key
/// (below 2^53). Returns the records of all ranks, one per key in increasing key order, where
/// `fold(first, later)` has folded each later record of a key (in rank order, then in each
/// rank's order) into the first. On one process the records come back sorted by key and folded
/// the same way.
template <class Fold>
std::vector<double> merge_over_ranks(engine::StepContext& ctx, std::span<const double> records, std::size_t width, Fold fold) {
  const std::vector<double> all = ctx.ranks() > 1 ? ctx.all_gather(records) : std::vector<double>(records.begin(), records.end());
  const std::size_t n = all.size() / width;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[a * width] < all[b * width]; });
  std::vector<double> merged;
  merged.reserve(all.size());
  for (std::size_t k = 0; k < n; ++k) {
    const double* r = &all[order[k] * width];
    if (!merged.empty() && merged[merged.size() - width] == r[0]) fold(std::span<double>(&merged[merged.size() - width], width),
                                                                      std::span<const double>(r, width));
    else merged.insert(merged.end(), r, r + width);
  }
  return merged;
}

/// The record of `key` in merged records (merge_over_ranks), or null.
inline const double* find_record(const std::vector<double>& merged, std::size_t width, double key) {
  std::size_t lo = 0, hi = merged.size() / width;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (merged[mid * width] < key) lo = mid + 1;
    else hi = mid;
  }
  return lo < merged.size() / width && merged[lo * width] == key ? &merged[lo * width] : nullptr;
}

}  // namespace systems::common
