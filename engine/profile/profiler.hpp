// SPDX-License-Identifier: MIT
#pragma once
/// @file Per-system timing, task throughput and the Chrome-trace file.
///
/// Every node body of a step graph is wrapped with two timestamps (the Taskflow observer idea;
/// TBB observers see threads, not flow-graph nodes). At the end of a run the profiler gives, per
/// system: calls, total, mean and share of the step; for the run: tasks per second and how busy
/// the cores were (process CPU time over wall time times threads). With tracing on, each task
/// becomes a Chrome "complete" event on the thread that ran it (open in chrome://tracing or
/// https://ui.perfetto.dev).
#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace engine {

class Profiler {
 public:
  using clock = std::chrono::steady_clock;
  explicit Profiler(bool trace = false, std::size_t max_events = 400000);

  int add_system(const std::string& name);
  void record(int slot, clock::time_point t0, clock::time_point t1);
  void add_step(double seconds) { step_seconds_ += seconds, ++steps_; }

  struct Stats {
    std::string name;
    long calls = 0;
    double total_s = 0.0;
  };
  const std::vector<Stats>& stats() const { return stats_; }
  double step_seconds() const { return step_seconds_; }
  long steps() const { return steps_; }
  long tasks() const;
  /// Writes the events as a Chrome trace (JSON array format).
  void write_chrome_trace(const std::string& path) const;
  /// A table of the systems sorted by total time, for the end of a run.
  std::string table() const;

 private:
  struct Event {
    int slot, thread;
    double t0_us, dur_us;
  };
  bool trace_;
  std::size_t max_events_;
  clock::time_point epoch_;
  std::vector<Stats> stats_;
  mutable std::mutex mutex_;
  std::vector<Event> events_;
  double step_seconds_ = 0.0;
  long steps_ = 0;
};

/// Process CPU time (user + system) in seconds.
double process_cpu_seconds();

}  // namespace engine
