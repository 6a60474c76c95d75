// SPDX-License-Identifier: MIT
#pragma once
/// @file summary.json: what a run was, what it cost and what it measured, written whole or not at
/// all (beside the file, then renamed). Simulation fills a SummaryRecord at the end of a run, failed
/// or not; this file only knows the fields and their order (engine/io/summary_reader.hpp reads
/// them back, `floe report` and floe_results show them).
#include <string>
#include <utility>
#include <vector>

namespace engine {

struct SummaryRecord {
  std::string scene, file, status, error;
  int dimension = 3;
  double spacing_m = 0.0;
  long resumed_from_step = -1;  ///< -1: not resumed
  std::vector<std::pair<std::string, long>> particles;  ///< by kind, in kind order
  long steps = 0;
  double simulated_time_s = 0.0, wall_time_s = 0.0;
  int threads = 1, ranks = 1;
  double particle_steps_per_s = 0.0, core_us_per_particle_step = 0.0, cpu_utilisation = 0.0;
  long peak_rss_bytes = 0;
  double peak_rss_bytes_per_particle = 0.0, tasks_per_s = 0.0;
  std::size_t graph_nodes = 0, graph_edges = 0, graph_critical_path = 0;
  struct System {
    std::string name;
    long calls = 0;
    double total_s = 0.0, share = 0.0, comm_wait_s = 0.0;
  };
  std::vector<System> systems;
  std::vector<std::pair<std::string, double>> observables;  ///< in first-set order
};

/// The JSON text of `s` (with floe's version, commit and this machine, engine/core/provenance.hpp).
std::string summary_json(const SummaryRecord& s);
/// Writes summary_json(s) to `path` through `path.tmp` and a rename, both listed in the run's
/// files first; a failed write throws WriteError naming the file.
void write_run_summary(const std::string& path, const SummaryRecord& s);

}  // namespace engine
