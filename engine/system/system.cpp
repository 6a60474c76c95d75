// SPDX-License-Identifier: MIT
#include "engine/system/system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace engine {

std::string_view to_string(Phase p) {
  switch (p) {
    case Phase::Begin: return "begin";
    case Phase::Neighbour: return "neighbour";
    case Phase::Predict: return "predict";
    case Phase::Collide: return "collide";
    case Phase::Pressure: return "pressure";
    case Phase::Correct: return "correct";
    case Phase::Rigid: return "rigid";
    case Phase::Couple: return "couple";
    case Phase::Observe: return "observe";
  }
  return "?";
}

void Diagnostics::report(const std::string& name, double value, OverRanks how, double weight) {
  std::lock_guard lock(mutex_);
  rules_[name] = {how, weight};
  for (auto& [n, v] : values_)
    if (n == name) {
      v = value;
      return;
    }
  values_.emplace_back(name, value);
}

double Diagnostics::get(const std::string& name, double fallback) const {
  std::lock_guard lock(mutex_);
  for (const auto& [n, v] : values_)
    if (n == name) return v;
  return fallback;
}

std::pair<OverRanks, double> Diagnostics::rule(const std::string& name) const {
  std::lock_guard lock(mutex_);
  const auto it = rules_.find(name);
  return it == rules_.end() ? std::pair{OverRanks::Same, 1.0} : it->second;
}

std::vector<double> Diagnostics::over_ranks(const std::vector<std::string>& names, const Communicator& comm) const {
  std::vector<double> mine;  // value, weight per column (NaN: not reported on this rank)
  for (const auto& n : names) mine.push_back(get(n, std::nan(""))), mine.push_back(rule(n).second);
  const std::size_t m = names.size();
  if (comm.ranks() == 1) {
    std::vector<double> values(m);
    for (std::size_t c = 0; c < m; ++c) values[c] = mine[2 * c];
    return values;
  }
  // Gathered, not reduced by MPI: combined here in rank order, the same bits on every run.
  const std::vector<double> all = comm.gather(mine);
  std::vector<double> values(m);
  const auto P = static_cast<std::size_t>(comm.ranks());
  for (std::size_t c = 0; c < m; ++c) {
    const OverRanks how = rule(names[c]).first;
    double sum = 0.0, weighted = 0.0, weights = 0.0, largest = -std::numeric_limits<double>::infinity();
    bool any = false;
    for (std::size_t r = 0; r < P; ++r) {
      const double v = all[r * 2 * m + 2 * c], w = all[r * 2 * m + 2 * c + 1];
      if (std::isnan(v)) continue;
      any = true, sum += v, weighted += w * v, weights += w, largest = std::max(largest, v);
    }
    switch (how) {
      case OverRanks::Same: values[c] = all[2 * c]; break;  // rank 0's
      case OverRanks::Sum: values[c] = any ? sum : std::nan(""); break;
      case OverRanks::Max: values[c] = any ? largest : std::nan(""); break;
      case OverRanks::Mean: values[c] = !any ? std::nan("") : weights > 0.0 ? weighted / weights : 0.0; break;
    }
  }
  return values;
}

StepContext::StepContext(ParticleStore& store, ResourceStore& resources, const SceneInfo& scene, Diagnostics& diag,
                         const System& system, AccessList access)
    : store_(store), resources_(resources), scene_(scene), diag_(diag), system_(system), access_(std::move(access)) {}

std::string_view StepContext::system_name() const { return system_.name(); }

void StepContext::check(std::string_view name, bool write) const {
  const Access* a = access_.find(name);
  if (!a || (write && !a->write))
    throw std::logic_error(fmt::format("system '{}' {} '{}' without declaring it in declare()", system_.name(),
                                       write ? "writes" : "reads", name));
}

void StepContext::fail_message(const std::string& message) const {
  const Clock& c = resources_.get<Clock>();
  throw NumericalError(fmt::format("step {}, t = {:.6g} s, system {}: {}", c.step, c.time, system_.name(), message));
}

std::unique_ptr<StepContext> StepContext::nested(const System& inner, AccessList access) const {
  for (const auto& a : access.items()) {
    const Access* mine = access_.find(a.name);
    if (!mine || (a.write && !mine->write))
      throw std::logic_error(fmt::format("system '{}' runs '{}', which {} '{}': '{}' must declare it too", system_.name(),
                                         inner.name(), a.write ? "writes" : "reads", a.name, system_.name()));
  }
  auto c = std::make_unique<StepContext>(store_, resources_, scene_, diag_, inner, std::move(access));
  c->profiler_ = profiler_;
  c->comm_ = comm_;
  return c;
}

std::vector<double> Communicator::gather(std::span<const double> mine) const { return {mine.begin(), mine.end()}; }

const Communicator& serial_communicator() {
  static const Communicator serial;
  return serial;
}

void StepContext::check_communication() const {
  if (comm_->ranks() > 1) check(Communication::kName, true);
}

void StepContext::all_sum(std::span<double> values) {
  communicate([&] { comm_->sum(values); });
}

void StepContext::all_max(std::span<double> values) {
  communicate([&] { comm_->max(values); });
}

std::vector<double> StepContext::all_gather(std::span<const double> mine) {
  std::vector<double> all;
  communicate([&] { all = comm_->gather(mine); });
  return all;
}

ParticleStore& StepContext::exchange_store(std::span<const std::string> written_columns) {
  if (written_columns.empty()) check(Structural::kName, true);
  for (const auto& c : written_columns) check(c, true);
  return store_;
}

void StepContext::permute(std::size_t begin, std::span<const Index> perm) {
  check(Structural::kName, true);
  store_.permute(begin, perm);
}

}  // namespace engine
