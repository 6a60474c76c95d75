// SPDX-License-Identifier: MIT
#pragma once
/// @file Summary statistics of one observable over an ensemble's members.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace engine {

struct SampleSummary {
  std::size_t n = 0;  ///< finite values (a member that failed or never saw the event gives none)
  double mean = std::numeric_limits<double>::quiet_NaN(), sd = mean, min = mean, max = mean, q10 = mean, q50 = mean,
         q90 = mean;
};

/// Quantile q of sorted values by linear interpolation between order statistics (Hyndman & Fan
/// 1996, definition 7: numpy's and R's default), so that tools reading ensemble.csv agree.
inline double quantile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// Mean, sample standard deviation (n - 1), extremes and the 10/50/90 % quantiles of the finite
/// values; NaN where there are too few.
inline SampleSummary summarise(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return !std::isfinite(x); }), values.end());
  SampleSummary s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double x : values) sum += x;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n > 1) {
    double ss = 0.0;
    for (double x : values) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  }
  s.min = values.front(), s.max = values.back();
  s.q10 = quantile_sorted(values, 0.1), s.q50 = quantile_sorted(values, 0.5), s.q90 = quantile_sorted(values, 0.9);
  return s;
}

}  // namespace engine
