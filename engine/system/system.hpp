// SPDX-License-Identifier: MIT
#pragma once
/// @file What a system is: a named unit of work that declares what it reads and writes.
///
/// The step graph is derived from these declarations (see graph/step_graph.hpp). A system can
/// only reach the columns and resources it declared: StepContext checks every request against
/// the declaration, so the graph's edges cannot silently go stale.
#include "engine/core/error.hpp"
#include "engine/core/types.hpp"
#include "engine/parallel/communicator.hpp"
#include "engine/scene/scene_info.hpp"
#include "engine/store/component.hpp"
#include "engine/store/particle_store.hpp"
#include "engine/store/resources.hpp"
#include "engine/store/state.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

/// Coarse stages of a step. Systems are ordered by phase first, then by their order in the
/// scene; inside that order only shared components or resources create edges.
enum class Phase { Begin, Neighbour, Predict, Collide, Pressure, Correct, Rigid, Couple, Observe };
std::string_view to_string(Phase p);

struct Access {
  std::string name;
  bool write = false;
  bool resource = false;
  bool optional = false;  ///< a resource read only if some system provides it (checked with ctx.has)
  /// For a component: creates its column (the engine creates every declared column before
  /// step 1, so the set of columns is the same at every step: snapshots and checkpoints).
  void (*create_column)(ParticleStore&) = nullptr;
  /// For a resource a system writes: creates it (default-constructed) when the graph is built,
  /// so no graph node ever inserts into the store while another one reads it.
  void (*create_resource)(ResourceStore&) = nullptr;
};

/// The list a system fills in `declare()`: `list.read<Position>().write<Velocity>()`.
class AccessList {
 public:
  template <class T>
  AccessList& read() {
    add(std::string(T::kName), false, !ComponentType<T>, false, column_maker<T>());
    return *this;
  }
  /// A resource the system uses when the scene has it and does without otherwise (it asks
  /// ctx.has<T>() first): the graph orders it after a writer, and a scene without one is fine.
  template <class T>
  AccessList& read_if_present() {
    add(std::string(T::kName), false, true, true);
    return *this;
  }
  template <class T>
  AccessList& write() {
    add(std::string(T::kName), true, !ComponentType<T>, false, column_maker<T>(), resource_maker<T>());
    return *this;
  }
  const std::vector<Access>& items() const { return items_; }
  const Access* find(std::string_view name) const {
    for (const auto& a : items_)
      if (a.name == name) return &a;
    return nullptr;
  }

 private:
  template <class T>
  static auto column_maker() -> void (*)(ParticleStore&) {
    if constexpr (ComponentType<T>) return [](ParticleStore& s) { s.declare<T>(); };
    else return nullptr;
  }
  template <class T>
  static auto resource_maker() -> void (*)(ResourceStore&) {
    if constexpr (!ComponentType<T> && ResourceType<T> && std::is_default_constructible_v<T>)
      return [](ResourceStore& s) { s.get<T>(); };
    else return nullptr;
  }
  void add(std::string name, bool write, bool resource, bool optional = false, void (*make)(ParticleStore&) = nullptr,
           void (*make_resource)(ResourceStore&) = nullptr) {
    for (auto& a : items_)
      if (a.name == name) {
        a.write = a.write || write;           // a write implies the read
        a.optional = a.optional && optional;  // a plain read of it elsewhere makes it required
        if (make_resource) a.create_resource = make_resource;
        return;
      }
    items_.push_back({std::move(name), write, resource, optional, make, make_resource});
  }
  std::vector<Access> items_;
};

/// A system that communicates declares the ordering token only where there is anyone to talk
/// to: a run on one process keeps the step graph it always had.
inline void declare_communication(AccessList& a, int ranks) {
  if (ranks > 1) a.write<Communication>();
}
inline void declare_communication(AccessList& a, const SceneInfo& scene) { declare_communication(a, scene.ranks); }

/// How a diagnostic becomes the run's value on several ranks (diagnostics.csv, written by rank
/// 0); on one process every rule gives the value as reported.
enum class OverRanks : std::uint8_t {
  Same,  ///< already the run's on every rank (from reduced or replicated state): rank 0's value
  Sum,   ///< each rank reports its own particles' share (ghosts left out): the sum
  Max,   ///< each rank its own largest: the largest
  Mean,  ///< each rank its mean over `weight` items: the mean weighted by them
};

/// Per-step scalar diagnostics (PPE iterations, residual, ...): a thread-safe sink, like a log,
/// so it is not part of the access declarations. Columns keep their first-report order.
class Diagnostics {
 public:
  void report(const std::string& name, double value, OverRanks how, double weight = 1.0);
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }
  double get(const std::string& name, double fallback = 0.0) const;
  /// The rule and weight `name` was last reported with (Same and 1 for a name never reported
  /// since a checkpoint restored it).
  std::pair<OverRanks, double> rule(const std::string& name) const;
  /// The run's value of each of `names` (NaN for one no rank reported): on several ranks each
  /// rank's values combined by their rule in rank order, the same bits on every rank and run;
  /// collective there. On one process the values as reported.
  std::vector<double> over_ranks(const std::vector<std::string>& names, const Communicator& comm) const;
  /// Puts back the values a checkpoint held (the columns of diagnostics.csv keep their order).
  void restore(std::vector<std::pair<std::string, double>> values) {
    std::lock_guard lock(mutex_);
    values_ = std::move(values);
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, double>> values_;
  std::map<std::string, std::pair<OverRanks, double>> rules_;
};

class System;
class Profiler;

/// The door through which a running system reaches the store; checks its declarations.
class StepContext {
 public:
  StepContext(ParticleStore& store, ResourceStore& resources, const SceneInfo& scene, Diagnostics& diag,
              const System& system, AccessList access);

  template <ComponentType C>
  std::span<const typename C::value_type> read() const {
    check(C::kName, false);
    return store_.column<C>();
  }
  template <ComponentType C>
  std::span<typename C::value_type> write() {
    check(C::kName, true);
    return store_.column<C>();
  }
  template <ResourceType R>
  const R& resource() const {
    check(R::kName, false);
    return resources_.get<R>();
  }
  /// True if the (declared) resource exists; read() of a missing resource throws.
  template <ResourceType R>
  bool has() const {
    check(R::kName, false);
    return resources_.has<R>();
  }
  template <ResourceType R>
  R& resource_mut() {
    check(R::kName, true);
    return resources_.get<R>();
  }

  const ParticleStore& layout() const { return store_; }  ///< sizes and kind ranges only
  template <ParticleKindEnum K>
  IndexRange range(K k) const {
    return store_.range(k);
  }
  template <ParticleKindEnum K>
  IndexRange range(K first, K last) const {
    return store_.range(first, last);
  }
  const SceneInfo& scene() const { return scene_; }
  /// The clock is advanced by the engine between steps; every system may read it.
  const Clock& clock() const { return resources_.get<Clock>(); }
  /// A diagnostics.csv column; `how` says what several ranks' values make (see OverRanks).
  void report(const std::string& name, double value, OverRanks how, double weight = 1.0) {
    diag_.report(name, value, how, weight);
  }

  /// Reductions over the ranks of a decomposed run (identities on one process); each call's
  /// time is this system's communication wait. On more than one rank the system must have
  /// declared Communication (declare_communication).
  int ranks() const { return comm_->ranks(); }
  int rank() const { return comm_->rank(); }
  void all_sum(std::span<double> values);
  double all_sum(double v) {
    all_sum(std::span<double>(&v, 1));
    return v;
  }
  void all_max(std::span<double> values);
  double all_max(double v) {
    all_max(std::span<double>(&v, 1));
    return v;
  }
  /// Every rank's `mine`, concatenated in rank order (Communicator::gather).
  std::vector<double> all_gather(std::span<const double> mine);
  /// Times `f` (a system's own messages: a halo refresh, a distributed solve) as communication.
  template <class F>
  void communicate(F&& f) {
    check_communication();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    comm_wait_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  /// Seconds this system spent in communication so far (summary.json, per system).
  double communication_wait_s() const { return comm_wait_s_; }
  const Communicator& communicator() const { return *comm_; }
  void set_communicator(const Communicator* c) { comm_ = c; }
  /// The store itself, for the systems that move particles between processes (migration: a
  /// Structural write) or refresh ghost copies of declared columns; checks those declarations.
  ParticleStore& exchange_store(std::span<const std::string> written_columns);
  const AccessList& access() const { return access_; }
  std::string_view system_name() const;

  /// Builds the NumericalError for this system at this step: "step S, t = T s, system N: ...".
  template <class... Args>
  [[noreturn]] void fail(fmt::format_string<Args...> f, Args&&... args) const {
    fail_message(fmt::format(f, std::forward<Args>(args)...));
  }
  [[noreturn]] void fail_message(const std::string& message) const;

  /// Reorders particles (a structural change); only for systems declaring Structural.
  void permute(std::size_t begin, std::span<const Index> perm);

  /// A context for a system that runs inside this one (the inner graph of a sub-cycle): same
  /// store and resources. Its access must be part of this system's declaration, so the edges
  /// of the outer graph stay true; throws std::logic_error otherwise.
  std::unique_ptr<StepContext> nested(const System& inner, AccessList access) const;
  /// The run's profiler (null in bare tests); inner graphs record their systems in it.
  Profiler* profiler() const { return profiler_; }
  void set_profiler(Profiler* p) { profiler_ = p; }

 private:
  void check(std::string_view name, bool write) const;
  ParticleStore& store_;
  ResourceStore& resources_;
  const SceneInfo& scene_;
  Diagnostics& diag_;
  const System& system_;
  AccessList access_;
  Profiler* profiler_ = nullptr;
  const Communicator* comm_ = &serial_communicator();
  double comm_wait_s_ = 0.0;
  void check_communication() const;
};

/// Ordering token for a structural change (reordering particles): a write of it is a barrier.
struct Structural {
  static constexpr std::string_view kName = "structural";
};

class System {
 public:
  virtual ~System() = default;
  virtual std::string_view name() const = 0;
  virtual Phase phase() const = 0;
  /// Lists every component and resource the system reads or writes.
  virtual void declare(AccessList& access) const = 0;
  /// Called once after the scene is built and before the first step.
  virtual void setup(StepContext&) {}
  /// One execution per step (or per sub-step inside a sub-cycle).
  virtual void run(StepContext& ctx) = 0;
  /// One line for `floe check`.
  virtual std::string describe() const { return {}; }
  /// True for a system that gives the single-process result on a decomposed store: it touches
  /// only owned particles or writes columns the halo refreshes after it, and reduces over the
  /// ranks whatever it sums. A scene on several ranks with any other system is refused.
  virtual bool runs_on_ranks() const { return false; }
  /// What the system carries from one step to the next in its own members (an observer's
  /// running maximum, each body's velocity at the last run), for checkpoints: `floe resume`
  /// calls load() after setup() and must then continue with the very same numbers. Columns and
  /// resources are saved by the engine; a member that setup() or each run() recomputes is not
  /// state. See engine/store/state.hpp.
  virtual void save(StateSection& /*out*/) const {}
  virtual void load(const StateSection& /*in*/) {}
};

/// Convenience base: name and phase from the class's kName / kPhase.
template <class Derived>
class SystemBase : public System {
 public:
  std::string_view name() const override { return Derived::kName; }
  Phase phase() const override { return Derived::kPhase; }
};

}  // namespace engine
