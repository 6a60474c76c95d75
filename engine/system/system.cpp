// SPDX-License-Identifier: MIT
#include "engine/system/system.hpp"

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

void Diagnostics::report(const std::string& name, double value) {
  std::lock_guard lock(mutex_);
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
