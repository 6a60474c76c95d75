// SPDX-License-Identifier: MIT
#pragma once
/// @file Reading back the summary.json a run wrote: its status and its observables.
#include <string>
#include <utility>
#include <vector>

namespace engine {

/// The `"status"` and the `"observables": {...}` object of a summary.json floe wrote (flat, one
/// `"name": number|null` an entry): enough JSON for our own file, not a JSON parser.
struct RunSummary {
  std::string status;  ///< "" when there is no summary (or no status in it)
  std::vector<std::pair<std::string, double>> observables;  ///< in the file's order; null reads NaN
  std::vector<std::pair<std::string, long>> particles;      ///< "particles": count per kind (and "total")
};

/// Reads `path`; a missing or unreadable file gives an empty summary.
RunSummary read_run_summary(const std::string& path);

}  // namespace engine
