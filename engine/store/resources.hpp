// SPDX-License-Identifier: MIT
#pragma once
/// @file Resources: non-particle data shared by systems (EnTT's "context variables").
/// Each resource type has a `kName`; systems declare reads and writes of it like components.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"

#include <any>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <unordered_map>
#include <vector>

namespace engine {

/// Simulated time and the time step of the step being computed.
struct Clock {
  static constexpr std::string_view kName = "clock";
  long step = 0;        ///< number of completed steps
  double time = 0.0;    ///< simulated time at the start of the step [s]
  double dt = 0.0;      ///< time step of the current step [s]; written by a time-step system
  double end_time = 0.0;
};

class ResourceStore {
 public:
  template <ResourceType R, class... Args>
  R& emplace(Args&&... args) {
    auto& slot = items_[std::string(R::kName)];
    slot.template emplace<R>(std::forward<Args>(args)...);
    return *std::any_cast<R>(&slot);
  }
  template <ResourceType R>
  R& get() {
    auto it = items_.find(std::string(R::kName));
    if (it == items_.end()) return emplace<R>();
    R* p = std::any_cast<R>(&it->second);
    if (!p) throw std::logic_error("resource '" + std::string(R::kName) + "' has another type");
    return *p;
  }
  template <ResourceType R>
  const R& get() const {
    auto it = items_.find(std::string(R::kName));
    const R* p = it == items_.end() ? nullptr : std::any_cast<R>(&it->second);
    if (!p) throw std::logic_error("resource '" + std::string(R::kName) + "' is missing");
    return *p;
  }
  template <ResourceType R>
  bool has() const {
    return items_.count(std::string(R::kName)) != 0;
  }
  bool has(const std::string& name) const { return items_.count(name) != 0; }

 private:
  std::map<std::string, std::any> items_;
};

}  // namespace engine

namespace engine {

/// Values of the scene's declared observables at the last output time (name -> value).
/// Written by the observe/... systems, read by the engine for observables.csv and summary.json.
struct Observables {
  static constexpr std::string_view kName = "observables";
  std::vector<std::pair<std::string, double>> values;  ///< in first-set order: the CSV's columns
  void set(const std::string& name, double v) {
    // Found through an index: one observe pass over n observables stays O(n), not O(n^2).
    const auto [it, added] = index.try_emplace(name, values.size());
    if (added) values.emplace_back(name, v);
    else values[it->second].second = v;
  }
  std::unordered_map<std::string, std::size_t> index;  ///< name -> position in values
};

/// Tables an observer produces at one moment (a free-surface profile at t = 0.41 s): the engine
/// writes each to DIR/<file>.csv after the observe pass that filled it, and empties the list.
struct ObservedTables {
  static constexpr std::string_view kName = "observed_tables";
  struct Table {
    std::string file;  ///< name inside the output directory, e.g. "profile_0.41.csv"
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;
  };
  std::vector<Table> pending;
};

}  // namespace engine
