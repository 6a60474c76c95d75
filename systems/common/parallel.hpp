// SPDX-License-Identifier: MIT
#pragma once
/// @file Parallel loops and reductions used by the MPS systems.
/// Reductions are deterministic (fixed chunks, fixed combination order), so results do not
/// depend on the number of threads.
#include "engine/core/types.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>

#include <algorithm>
#include <limits>

namespace systems::common {

using engine::Index;
using engine::as_size;

inline constexpr Index kGrain = 1024;

template <class F>
void parallel_range(Index begin, Index end, F&& f) {
  if (end <= begin) return;
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<Index>(begin, end, kGrain), [&](const auto& r) {
    for (Index i = r.begin(); i != r.end(); ++i) f(i);
  });
}

template <class F>
double parallel_sum(Index begin, Index end, F&& f) {
  if (end <= begin) return 0.0;
  return oneapi::tbb::parallel_deterministic_reduce(
      oneapi::tbb::blocked_range<Index>(begin, end, kGrain), 0.0,
      [&](const auto& r, double acc) {
        for (Index i = r.begin(); i != r.end(); ++i) acc += f(i);
        return acc;
      },
      [](double a, double b) { return a + b; });
}

/// Largest f(i) over [begin, end); -infinity for an empty range, so a caller's "none found"
/// value (any f(i) below every real one, e.g. -1e300) comes out as itself, and all-negative
/// values (a coordinate below z = 0) are not lifted to 0.
template <class F>
double parallel_max(Index begin, Index end, F&& f) {
  constexpr double none = -std::numeric_limits<double>::infinity();
  if (end <= begin) return none;
  return oneapi::tbb::parallel_reduce(
      oneapi::tbb::blocked_range<Index>(begin, end, kGrain), none,
      [&](const auto& r, double acc) {
        for (Index i = r.begin(); i != r.end(); ++i) acc = std::max(acc, f(i));
        return acc;
      },
      [](double a, double b) { return std::max(a, b); });
}

}  // namespace systems::common
