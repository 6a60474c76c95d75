// SPDX-License-Identifier: MIT
#pragma once
/// @file Resources: non-particle data shared by systems (EnTT's "context variables").
/// Each resource type has a `kName`; systems declare reads and writes of it like components.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"
#include "engine/store/state.hpp"

#include <algorithm>
#include <any>
#include <cmath>
#include <map>
#include <memory>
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
  /// The step `chosen` by a time-step system, fitted so that the run ends at end_time exactly:
  /// once at most kStepsFittedToEnd steps are left, the time left is shared equally among as
  /// many steps as it needs. A step shrinks once, by at most 1/kStepsFittedToEnd, and never to a
  /// sliver: the MPS pressure (a source over dt^2) would jump at a cut-short last step.
  static constexpr double kStepsFittedToEnd = 20;
  double fitted_to_end(double chosen) const {
    const double left = end_time - time;
    if (!(left > 0.0) || !(chosen > 0.0)) return chosen;
    const double steps = std::ceil(left / chosen * (1.0 - 1e-12));
    return steps <= kStepsFittedToEnd ? left / std::max(steps, 1.0) : chosen;
  }
  void save(StateSection& out) const {
    out.put("step", step), out.put("time", time), out.put("dt", dt), out.put("end_time", end_time);
  }
  void load(const StateSection& in) {
    step = in.get<long>("step"), time = in.get<double>("time"), dt = in.get<double>("dt");
    end_time = in.get<double>("end_time");
  }
};

/// A resource that carries state from step to step (bodies, the neighbour list with its build
/// count, the DEM contact history) defines save() and load(); the store then writes it to every
/// checkpoint and restores it on resume. A resource without them is rebuilt by its systems
/// (the interactions of a step, the PPE matrix).
template <class R>
concept CheckpointedResource = requires(const R& r, R& m, StateSection& out, const StateSection& in) {
  r.save(out);
  m.load(in);
};

class ResourceStore {
 public:
  template <ResourceType R, class... Args>
  R& emplace(Args&&... args) {
    const std::string name(R::kName);
    auto& slot = items_[name];
    slot.template emplace<R>(std::forward<Args>(args)...);
    if constexpr (CheckpointedResource<R>) {
      savers_[name] = {[](const std::any& a, StateSection& out) { std::any_cast<const R&>(a).save(out); },
                       [](std::any& a, const StateSection& in) { std::any_cast<R&>(a).load(in); }};
      // A resource first made after the restore (a system makes it at its first run) takes its
      // state from the checkpoint now.
      if (restoring_) load_one(name);
    }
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

  /// Writes every checkpointed resource under "resources/<name>/", and their names.
  void save(StateArchive& archive) const {
    std::vector<std::string> names;
    for (const auto& [name, fns] : savers_) {
      StateSection out(archive, "resources/" + name + "/");
      fns.save(items_.at(name), out);
      names.push_back(name);
    }
    StateSection(archive, "resources/").put_strings("names", names);
  }
  /// Restores every checkpointed resource that exists now from `archive`, and each one made
  /// later at its creation (the archive is kept until finish_restore()).
  void restore(std::shared_ptr<const StateArchive> archive) {
    restoring_ = std::move(archive);
    for (const auto& [name, fns] : savers_) load_one(name);
  }
  void finish_restore() { restoring_.reset(); }

 private:
  void load_one(const std::string& name) {
    const StateSection root(*restoring_, "resources/");
    const auto listed = root.get_strings("names");
    if (std::find(listed.begin(), listed.end(), name) == listed.end())
      throw CheckpointError("it holds no resource '" + name + "', which this scene's systems keep (written by another floe version)");
    savers_.at(name).load(items_.at(name), StateSection(*restoring_, "resources/" + name + "/"));
  }
  struct SaveLoad {
    void (*save)(const std::any&, StateSection&);
    void (*load)(std::any&, const StateSection&);
  };
  std::map<std::string, std::any> items_;
  std::map<std::string, SaveLoad> savers_;
  std::shared_ptr<const StateArchive> restoring_;
};

/// Rows a system produces at every step (a structure's load): the engine appends each series'
/// rows to DIR/<file> after the step (RunFiles::write_series), opening the file with its
/// columns at the first row, and carries the files across a checkpoint like observables.csv.
/// A system registers its series in setup() (add) and puts one row a step (row); the rows
/// must be the same on every rank (rank 0 writes them).
struct ObservedSeries {
  static constexpr std::string_view kName = "observed_series";
  struct Series {
    std::string file;  ///< name inside the output directory, e.g. "structures.csv"
    std::vector<std::string> columns;
    std::vector<std::vector<double>> pending;  ///< rows not written yet
  };
  std::vector<Series> series;
  /// The index of the series `file`, registered with `columns` if it is new (a second setup,
  /// as after a resume, finds the first).
  std::size_t add(const std::string& file, std::vector<std::string> columns) {
    for (std::size_t i = 0; i < series.size(); ++i)
      if (series[i].file == file) return i;
    series.push_back({file, std::move(columns), {}});
    return series.size() - 1;
  }
  void row(std::size_t index, std::vector<double> values) { series.at(index).pending.push_back(std::move(values)); }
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
  void save(StateSection& out) const {
    std::vector<std::string> names;
    std::vector<double> v;
    for (const auto& [n, x] : values) names.push_back(n), v.push_back(x);
    out.put_strings("names", names);
    out.put_vector("values", v);
  }
  void load(const StateSection& in) {
    const auto names = in.get_strings("names");
    std::vector<double> v;
    in.get_vector("values", v);
    if (v.size() != names.size()) throw CheckpointError("its observables have " + std::to_string(names.size()) +
                                                        " names but " + std::to_string(v.size()) + " values (damaged)");
    values.clear(), index.clear();
    for (std::size_t i = 0; i < v.size(); ++i) set(names[i], v[i]);
  }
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
