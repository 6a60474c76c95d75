// SPDX-License-Identifier: MIT
#include "engine/profile/profiler.hpp"

#include "engine/core/types.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace engine {

Profiler::Profiler(bool trace, std::size_t max_events) : trace_(trace), max_events_(max_events), epoch_(clock::now()) {}

int Profiler::add_system(const std::string& name) {
  stats_.push_back({name, 0, 0.0});
  return static_cast<int>(stats_.size()) - 1;
}

void Profiler::record(int slot, clock::time_point t0, clock::time_point t1) {
  // A slot belongs to one node, and a node never runs concurrently with itself: no lock needed.
  auto& s = stats_[as_size(slot)];
  ++s.calls;
  s.total_s += std::chrono::duration<double>(t1 - t0).count();
  if (!trace_) return;
  const double a = std::chrono::duration<double, std::micro>(t0 - epoch_).count();
  const double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
  const int thread = oneapi::tbb::this_task_arena::current_thread_index();
  std::lock_guard lock(mutex_);
  if (events_.size() < max_events_) events_.push_back({slot, thread, a, d});
}

long Profiler::tasks() const {
  long n = 0;
  for (const auto& s : stats_) n += s.calls;
  return n;
}

void Profiler::write_chrome_trace(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write trace file '" + path + "'");
  out << "[\n";
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const auto& e = events_[i];
    out << fmt::format(R"({{"name":"{}","cat":"system","ph":"X","pid":1,"tid":{},"ts":{:.3f},"dur":{:.3f}}})",
                       stats_[as_size(e.slot)].name, e.thread, e.t0_us, e.dur_us)
        << (i + 1 < events_.size() ? ",\n" : "\n");
  }
  out << "]\n";
}

std::string Profiler::table() const {
  std::vector<const Stats*> order;
  for (const auto& s : stats_) order.push_back(&s);
  std::sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->total_s > b->total_s; });
  std::string t = fmt::format("{:<28} {:>9} {:>11} {:>11} {:>7}\n", "system", "calls", "total [s]", "mean [ms]", "share");
  for (const auto* s : order) {
    const double share = step_seconds_ > 0 ? s->total_s / step_seconds_ : 0.0;
    t += fmt::format("{:<28} {:>9} {:>11.3f} {:>11.4f} {:>6.1f}%\n", s->name, s->calls, s->total_s,
                     s->calls ? 1e3 * s->total_s / static_cast<double>(s->calls) : 0.0, 100.0 * share);
  }
  return t;
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace engine
