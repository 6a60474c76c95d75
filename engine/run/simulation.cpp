// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "engine/run/simulation.hpp"

#include "engine/io/body_writer.hpp"
#include "engine/core/threads.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/output_manifest.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/summary_writer.hpp"
#include "engine/io/write_check.hpp"
#include "engine/run/run_files.hpp"
#include "engine/store/core_components.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <optional>

namespace engine {

namespace fs = std::filesystem;

std::atomic<bool> Simulation::stop_requested_{false};

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::Done: return "done";
    case RunStatus::Failed: return "failed";
    case RunStatus::Interrupted: return "interrupted";
    case RunStatus::WriteFailed: return "write_failed";
  }
  return "unknown";
}

namespace {
// The scene file's text, for checkpoints. Never throws: a file that is missing, a folder or
// unreadable is reported by SceneConfig::load, whichever of the two runs first.
std::string file_text(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return {};
  try {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {
    return {};
  }
}
}  // namespace

Simulation::Simulation(const std::string& scene_file, const std::vector<std::string>& overrides,
                       const SystemRegistry& registry, bool trace)
    : Simulation(scene_file, overrides, registry, [&] {
        LoadOptions load;
        load.trace = trace;
        return load;
      }()) {}

Simulation::Simulation(const std::string& scene_file, const std::vector<std::string>& overrides,
                       const SystemRegistry& registry, const LoadOptions& load)
    : Simulation(SceneConfig::load(scene_file), file_text(scene_file), overrides, registry, load) {}

std::unique_ptr<Simulation> Simulation::from_string(const std::string& text, const std::string& name,
                                                    const std::vector<std::string>& overrides,
                                                    const SystemRegistry& registry, const LoadOptions& load) {
  return std::unique_ptr<Simulation>(new Simulation(SceneConfig::from_string(text, name), text, overrides, registry, load));
}

Simulation::Simulation(std::shared_ptr<SceneConfig> cfg, std::string scene_text, const std::vector<std::string>& overrides,
                       const SystemRegistry& registry, const LoadOptions& load)
    : scene_text_(std::move(scene_text)), overrides_(overrides), force_(load.force), cfg_(std::move(cfg)),
      profiler_(load.trace) {
  for (const auto& o : overrides) cfg_->set_override(o);
  cfg_->set_force(load.force);
  cfg_->set_resolve_ensemble(load.ensemble);
  cfg_->set_memory_limit(load.memory_limit_bytes);
  root_ = std::make_unique<ConfigTable>(cfg_, &cfg_->root(), "", "");
  desc_ = read_scene(cfg_, *root_, registry);
  distribution_ = load.distribution;
  if (distribution_) comm_ = &distribution_->communicator();
  desc_.info.ranks = comm_->ranks();
  if (load.on_estimate) load.on_estimate(desc_);
  auto& bodies = resources_.emplace<BodyStore>();
  build_particles(desc_, store_, bodies, registry.particle_kinds());
  bodies.set_channels(registry.body_loads());
  auto& clock = resources_.emplace<Clock>();
  clock.end_time = desc_.end_time;
  resources_.emplace<Observables>();
  resources_.emplace<ObservedTables>();
  resources_.emplace<ObservedSeries>();

  std::vector<std::string> names = desc_.systems.empty()
                                       ? registry.pipeline(desc_.solver, desc_, cfg_->file() + ": solver")
                                       : desc_.systems;
  // A system listed twice would run twice a step (twice the viscosity, two PPE solves).
  for (std::size_t i = 0; i < desc_.systems.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (desc_.systems[i] == desc_.systems[j])
        throw SceneError(fmt::format("{}: systems: '{}' is listed twice (entries {} and {}); accepted: each system once",
                                     cfg_->file(), desc_.systems[i], j, i));
  auto system_tables = root_->table("system", "parameters of each system, [system.\"<family>/<name>\"]");
  for (const auto& n : names) {
    auto params = system_tables.table(n, "parameters of this system");
    SystemArgs args{params, *root_, desc_.info, desc_, registry};
    systems_.push_back(registry.create(n, args, cfg_->file() + ": systems"));
  }
  std::map<const System*, std::string> labels;  // observables are profiled under their names
  for (auto& o : desc_.observables) {
    SystemArgs args{o.table, *root_, desc_.info, desc_, registry};
    systems_.push_back(registry.create("observe/" + o.type, args, o.table.scene().file() + ": [[observable]] " + o.name));
    labels[systems_.back().get()] = fmt::format("observe/{}[{}]", o.type, o.name);
  }
  if (!desc_.systems.empty()) {
    // Before the unknown keys: without a time-step system the scene's [time] table is nobody's,
    // and "unknown key 'time'" would hide the cause.
    bool stepped = false;
    for (const auto& sys : systems_) {
      AccessList a;
      sys->declare(a);
      for (const auto& item : a.items()) stepped = stepped || (item.resource && item.write && item.name == Clock::kName);
    }
    if (!stepped)
      throw SceneError(fmt::format("{}: systems: no listed system sets the time step (writes '{}'): add mps/time_step (a "
                                   "fluid) or dem/frame_step (dry floes), or leave `systems` out for the solver's pipeline",
                                   cfg_->file(), Clock::kName));
  }
  cfg_->check_unknown_keys();
  if (comm_->ranks() > 1)
    for (const auto& sys : systems_)
      if (!sys->runs_on_ranks())
        throw SceneError(fmt::format("{}: system '{}' does not run on more than one rank yet ({} ranks); accepted on ranks: "
                                     "the MPS fluid with fixed and prescribed walls and the observers marked so in "
                                     "`floe describe`; run this scene on one rank",
                                     cfg_->file(), sys->name(), comm_->ranks()));
  if (distribution_) distribution_->prepare(resources_);

  std::stable_sort(systems_.begin(), systems_.end(),
                   [](const auto& a, const auto& b) { return a->phase() < b->phase(); });
  std::vector<AccessList> accesses(systems_.size());
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->declare(accesses[i]);
  check_every_read_resource_has_a_writer(accesses);
  // Every declared column and every written resource exists from the start: no graph node
  // inserts into a store another node reads, and the same columns are in every snapshot and
  // every checkpoint.
  for (const auto& list : accesses)
    for (const auto& a : list.items()) {
      if (a.create_column) a.create_column(store_);
      if (a.create_resource) a.create_resource(resources_);
    }
  std::vector<StepGraph::Node> step_nodes, observe_nodes;
  for (std::size_t i = 0; i < systems_.size(); ++i) {
    auto& s = systems_[i];
    contexts_.push_back(std::make_unique<StepContext>(store_, resources_, desc_.info, diagnostics_, *s, accesses[i]));
    contexts_.back()->set_profiler(&profiler_);
    contexts_.back()->set_communicator(comm_);
    const auto label = labels.count(s.get()) ? labels.at(s.get()) : std::string(s->name());
    labels_.push_back(label);
    StepGraph::Node node{s.get(), contexts_.back().get(), profiler_.add_system(label)};
    (s->phase() == Phase::Observe ? observe_nodes : step_nodes).push_back(node);
  }
  step_graph_ = std::make_unique<StepGraph>(std::move(step_nodes), &profiler_);
  observe_graph_ = std::make_unique<StepGraph>(std::move(observe_nodes), &profiler_);
}

// A resource one system reads must exist before step 1 (the engine's: clock, bodies, observables)
// or be written by another system of the scene; else the reader sees an empty one (a hand-made
// `systems` list without mps/number_density once crashed the water-level observer).
void Simulation::check_every_read_resource_has_a_writer(const std::vector<AccessList>& accesses) const {
  std::map<std::string, std::string> writer;
  for (std::size_t i = 0; i < systems_.size(); ++i)
    for (const auto& a : accesses[i].items())
      if (a.resource && a.write) writer.emplace(a.name, std::string(systems_[i]->name()));
  for (std::size_t i = 0; i < systems_.size(); ++i)
    for (const auto& a : accesses[i].items())
      if (a.resource && !a.write && !a.optional && !writer.count(a.name) && !resources_.has(a.name))
        throw SceneError(fmt::format("{}: systems: '{}' reads '{}', which no system of this scene writes; the `systems` list "
                                     "leaves out the system that computes it (floe systems lists them; leave `systems` out "
                                     "to get the solver's whole pipeline)",
                                     cfg_->file(), systems_[i]->name(), a.name));
}

std::vector<std::string> Simulation::system_names() const {
  std::vector<std::string> out;
  for (const auto& s : systems_) out.emplace_back(s->name());
  return out;
}

const System* Simulation::find_system(const std::string& name) const {
  for (const auto& s : systems_)
    if (s->name() == name) return s.get();
  return nullptr;
}

void Simulation::setup_once() {
  if (setup_done_) return;
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->setup(*contexts_[i]);
  // Every rank built and set up the whole scene alike; now each keeps its own share.
  if (distribution_ && comm_->ranks() > 1) distribution_->start(store_, resources_, desc_.info);
  setup_done_ = true;
}

void Simulation::step() {
  setup_once();
  auto& clock = resources_.get<Clock>();
  clock.dt = 0.0;
  const auto t0 = Profiler::clock::now();
  step_graph_->run();
  profiler_.add_step(std::chrono::duration<double>(Profiler::clock::now() - t0).count());
  if (!(clock.dt > 0.0))
    throw NumericalError(fmt::format("step {}: no system set a positive time step (dt = {})", clock.step, clock.dt));
  clock.time += clock.dt;
  ++clock.step;
}

void Simulation::observe() {
  setup_once();
  observe_graph_->run();
}


namespace {
// --checkpoint-every, checked as the scene's [output] checkpoint_every is.
void check_checkpoint_every(const std::optional<double>& flag, const Clock& clock) {
  if (!flag) return;
  const double every = *flag, left = clock.end_time - clock.time;
  if (!std::isfinite(every) || every < 0)
    scene_error("--checkpoint-every {}: accepted: a finite number of simulated seconds >= 0 (0: none)", every);
  if (every > 0 && !(left / every <= 1e7))
    scene_error("--checkpoint-every {}: gives {:.3g} checkpoints over the {:.4g} s left to run; accepted: at most 1e7 "
                "(every >= {:.3g} s, or 0: none)", every, left / every, left, left / 1e7);
}
}  // namespace

RunResult Simulation::run(const RunOptions& opt) {
  RunResult result;
  stop_requested_.store(false);
  const auto& clock = resources_.get<Clock>();
  const RunStart start{std::chrono::steady_clock::now(), process_cpu_seconds(), clock.time};
  const bool resumed = resume_ != nullptr;  // continues the folder's files from its checkpoint
  if (resumed) result.resumed_from_step = clock.step;
  first_step_ = clock.step;
  check_checkpoint_every(opt.checkpoint_every, clock);
  set_hdf5_error_printing(opt.verbose);

  // On several ranks rank 0 writes the run's files (every rank holds the same clock, observables
  // and bodies: they are reduced over the ranks), every rank its own snapshot and checkpoint file.
  const bool writes = opt.write_files && comm_->rank() == 0;
  std::unique_ptr<OutputFolder> folder;  // locked until the run has written its summary
  if (!resumed) {  // a fresh run's id, rank 0's on every rank (each keeps it in its checkpoint)
    run_id_ = OutputManifest::new_run_id();
    if (comm_->ranks() > 1) run_id_ = *gather_texts(*comm_, comm_->rank() == 0 ? std::optional(run_id_) : std::nullopt)[0];
  }
  if (writes) {
    folder = std::make_unique<OutputFolder>(opt.out_dir, opt.overwrite, resumed, run_id_, desc_.info.name, comm_->ranks());
    check_trace_file(opt.trace_file);
  }
  setup_once();
  // Every rank writes its snapshot file into the folder rank 0 has made (and emptied): wait for it.
  if (comm_->ranks() > 1 && opt.write_files) {
    double made = 1.0;
    comm_->max(std::span<double>(&made, 1));
  }
  RunFiles files(opt.out_dir, desc_.output, opt.checkpoint_every.value_or(desc_.output.checkpoint_every), opt.write_files,
                 *comm_);
  std::optional<WriteError> write_error;
  try {
    run_steps(opt, files, result, start);
  } catch (const NumericalError& e) {
    result.status = RunStatus::Failed;
    result.error = e.what();
    // The state the failure left, for a post-mortem (never resumed: checkpoint.h5 stays the
    // last good point). Best effort: the failure is the message, whatever happens here.
    // Not on several ranks: a failure may stop one rank alone, and the checkpoint is collective.
    if (writes && comm_->ranks() == 1 && files.checkpoint_every() > 0) try {
        take_checkpoint(opt.out_dir, files, "checkpoint.failed.h5", true);
      } catch (const std::exception&) {
      }
  } catch (const WriteError& e) {
    result.status = RunStatus::WriteFailed;
    result.error = e.what();
    write_error = e;
  }
  if (opt.progress) engine::print_stderr("\n");
  result.wall_s = start.elapsed();
  finish_run(opt, files, result, write_error, start);
  if (result.status == RunStatus::Failed) throw NumericalError(result.error);
  if (write_error) throw *write_error;  // the first failed write, naming its own file
  return result;
}

void Simulation::run_steps(const RunOptions& opt, RunFiles& files, RunResult& result, const RunStart& start) {
  auto& clock = resources_.get<Clock>();
  const auto& bodies = resources_.get<BodyStore>();
  if (resume_) files.resume(StateSection(*resume_, "output/"), clock);
  else files.start(store_, bodies, clock);
  // A stop (SIGINT, SIGTERM) reaches the ranks at different steps: on several ranks they
  // agree on it once a step, so all of them end the same step.
  auto stop_now = [&] {
    double stop = stop_requested_.load() ? 1.0 : 0.0;
    if (comm_->ranks() > 1) comm_->max(std::span<double>(&stop, 1));
    if (stop > 0.0) stop_requested_.store(true);
    return stop > 0.0;
  };
  double last_progress = -1.0;
  double largest_dt = 0.0;            // of this process's steps
  bool end_checkpoint_taken = false;  // the last one, before the steps fitted to end_time
  while (clock.time < clock.end_time - 1e-9 * desc_.output.every && !stop_now()) {
    step();
    if (resume_) resources_.finish_restore(), resume_.reset();  // every resource has its state now
    files.after_step(clock, diagnostics_);
    files.write_series(resources_.get<ObservedSeries>());
    if (files.output_due(clock)) {
      observe();
      files.write_outputs(clock, resources_.get<Observables>(), resources_.get<ObservedTables>(), bodies);
    }
    files.snapshot_if_due(store_, clock);
    // The last checkpoint is taken kStepsBeforeEnd of the largest steps before end_time,
    // before the steps fitted to end there (Clock::fitted_to_end): `floe resume DIR
    // --end-time T` then continues the steps a run straight to T takes, digit for digit.
    largest_dt = std::max(largest_dt, clock.dt);
    const bool near_end = clock.end_time - clock.time < kStepsBeforeEnd * largest_dt;
    if (!end_checkpoint_taken && (files.checkpoint_due(clock) || (near_end && files.checkpoint_every() > 0 &&
                                                                  opt.write_files))) {
      take_checkpoint(opt.out_dir, files, "checkpoint.h5", false);  // after the outputs: a resumed run starts with the next step
      files.checkpoint_written(clock);
      end_checkpoint_taken = near_end;
    }
    if (opt.progress && start.elapsed() - last_progress > 0.5) {
      last_progress = start.elapsed();
      print_progress(clock, last_progress, start.time);
    }
  }
  if (stop_requested_.load()) {
    result.status = RunStatus::Interrupted;
    // Stopped by a signal: the state at the end of the last whole step, for `floe resume`.
    if (opt.write_files) take_checkpoint(opt.out_dir, files, "checkpoint.h5", false);  // the ranks stopped at the same step
  } else if (opt.write_files && files.checkpoint_every() > 0 && !end_checkpoint_taken) {
    take_checkpoint(opt.out_dir, files, "checkpoint.h5", false);  // the end: `floe resume DIR --end-time T` runs it further
  }
}

void Simulation::finish_run(const RunOptions& opt, RunFiles& files, RunResult& result,
                            std::optional<WriteError>& write_error, const RunStart& start) {
  const auto& clock = resources_.get<Clock>();
  // A write that fails after the run stopped: the first failure leads (a numerical failure
  // stays the run's status and message; the failed write is added to it).
  auto note_write_failure = [&](const WriteError& e) {
    if (result.status == RunStatus::Failed || write_error) {
      result.error += fmt::format("; then a write failed too: {}", e.what());
    } else {
      result.status = RunStatus::WriteFailed, result.error = e.what(), write_error = e;
    }
  };
  // Particles by kind over all ranks (each counts its own; ghosts are copies): every rank takes
  // part in the sum, rank 0 writes it.
  std::vector<double> particles(store_.kind_count());
  for (std::size_t k = 0; k < particles.size(); ++k) particles[k] = static_cast<double>(store_.owned_range(k).size());
  comm_->sum(particles);
  if (opt.write_files) {
    // The files are closed (and the closes checked: a full disk can fail one) before the
    // summary, so "done" in summary.json means every file was written whole.
    try {
      if (result.status == RunStatus::Failed || result.status == RunStatus::Interrupted) files.post_mortem_snapshot(store_, clock);
      files.close();
    } catch (const WriteError& e) {
      note_write_failure(e);
    }
  }
  if (opt.write_files && comm_->rank() == 0) {
    try {
      write_summary(opt.out_dir + "/summary.json", result, result.wall_s, process_cpu_seconds() - start.cpu_s, particles);
    } catch (const WriteError& e) {
      note_write_failure(e);
    }
    if (!opt.trace_file.empty()) profiler_.write_chrome_trace(opt.trace_file);
  }
}

void Simulation::check_trace_file(const std::string& path) {
  // Checked before step 1, not after the run: a path that cannot be written would lose the trace.
  if (path.empty()) return;

  std::error_code ec;
  const bool was_there = fs::exists(path, ec);
  std::ofstream probe(path, std::ios::app);
  if (!probe || fs::is_directory(path, ec)) scene_error("--trace '{}': cannot be written; give a file in a writable folder", path);
  probe.close();
  if (!was_there) fs::remove(path, ec);
}

void Simulation::print_progress(const Clock& clock, double wall_s, double time0) const {
  const double rate = (clock.time - time0) / std::max(wall_s, 1e-9);
  const double eta = (clock.end_time - clock.time) / std::max(rate, 1e-12);
  engine::print_stderr("\r  t = {:.4f} / {:.4f} s   step {}   {:.1f} steps/s   ETA {:02d}:{:02d}:{:02d}   ", clock.time,
             clock.end_time, clock.step, static_cast<double>(clock.step - first_step_) / std::max(wall_s, 1e-9),
             static_cast<int>(eta / 3600), static_cast<int>(std::fmod(eta / 60, 60)), static_cast<int>(std::fmod(eta, 60)));
}

void Simulation::write_summary(const std::string& path, const RunResult& r, double wall_s, double cpu_s,
                               const std::vector<double>& particles) const {
  const auto& clock = resources_.get<Clock>();
  SummaryRecord s;
  s.scene = desc_.info.name, s.file = desc_.info.file, s.dimension = desc_.info.dimension;
  s.spacing_m = desc_.info.spacing, s.status = to_string(r.status);
  s.resumed_from_step = r.resumed_from_step, s.error = r.error;
  double total = 0.0;
  for (std::size_t k = 0; k < store_.kind_count(); ++k) {
    s.particles.emplace_back(store_.kind_name(k), static_cast<long>(particles[k]));
    total += particles[k];
  }
  // Rates count the steps this process computed (a resumed run's earlier steps took other time).
  // Processes of the run, each with `threads` threads; the rates count all their cores. CPU
  // utilisation and peak memory are rank 0's.
  const double psteps = total * static_cast<double>(clock.step - first_step_);
  s.steps = clock.step, s.simulated_time_s = clock.time, s.wall_time_s = wall_s;
  s.threads = worker_threads(), s.ranks = comm_->ranks();
  s.particle_steps_per_s = psteps / std::max(wall_s, 1e-12);
  s.core_us_per_particle_step = psteps > 0 ? 1e6 * wall_s * s.threads * s.ranks / psteps : 0.0;
  s.cpu_utilisation = cpu_s / std::max(wall_s * s.threads, 1e-12);
  rusage usage{};  // peak resident memory of the process so far (Linux: ru_maxrss in KiB)
  const long kib = getrusage(RUSAGE_SELF, &usage) == 0 ? usage.ru_maxrss : 0;
  s.peak_rss_bytes = 1024L * kib;
  s.peak_rss_bytes_per_particle = store_.size() ? 1024.0 * static_cast<double>(kib) / static_cast<double>(store_.size()) : 0.0;
  s.tasks_per_s = static_cast<double>(profiler_.tasks()) / std::max(wall_s, 1e-12);
  s.graph_nodes = step_graph_->nodes().size(), s.graph_edges = step_graph_->edges().size();
  s.graph_critical_path = step_graph_->critical_path_length();
  // Per system, the time its reductions and messages took (rank 0's: waiting for the slowest
  // rank shows up here, not in the other systems' times).
  std::map<std::string, double> comm_wait;
  for (std::size_t i = 0; i < contexts_.size(); ++i) comm_wait[labels_[i]] += contexts_[i]->communication_wait_s();
  for (const auto& st : profiler_.stats())
    s.systems.push_back({st.name, st.calls, st.total_s,
                         profiler_.step_seconds() > 0 ? st.total_s / profiler_.step_seconds() : 0.0,
                         comm_wait.count(st.name) ? comm_wait.at(st.name) : 0.0});
  s.observables = resources_.get<Observables>().values;
  write_run_summary(path, s);
}

std::string Simulation::describe() const {
  std::string s = fmt::format("scene '{}' ({}), {}D, l0 = {} m, end_time = {} s\n", desc_.info.name, desc_.info.file,
                              desc_.info.dimension, desc_.info.spacing, desc_.end_time);
  s += "built:";
  for (std::size_t k = 0; k < store_.kind_count(); ++k) s += fmt::format(" {} {}", store_.range(k).size(), store_.kind_name(k));
  s += fmt::format(" ({} in all)\n", store_.size());
  for (const auto& n : desc_.notes) s += "  " + n + "\n";
  // The time-step rule: whichever system writes the clock says how it sets the step.
  for (const auto& system : systems_) {
    AccessList access;
    system->declare(access);
    const Access* clock = access.find(Clock::kName);
    if (clock && clock->write)
      if (const auto rule = system->describe(); !rule.empty()) s += fmt::format("time step ({}): {}\n", system->name(), rule);
  }
  s += fmt::format("step graph ({} systems, {} edges, critical path {}):\n", step_graph_->nodes().size(),
                   step_graph_->edges().size(), step_graph_->critical_path_length());
  s += step_graph_->text();
  if (!observe_graph_->nodes().empty()) s += "observe graph (at output times):\n" + observe_graph_->text();
  return s;
}

std::string Simulation::dot() const { return step_graph_->dot(desc_.info.name); }

std::string Simulation::keys() const {
  std::string s;
  for (const auto& [table, keys] : cfg_->accepted()) {
    s += table.empty() ? "top level\n" : fmt::format("[{}]\n", table);
    for (const auto& [key, doc] : keys) {
      if (doc.type == "table" || doc.type == "array of tables") continue;  // listed as their own tables
      s += fmt::format("  {:<24} {:<20} {:<14} {}\n", key, doc.type, doc.fallback.empty() ? "-" : doc.fallback, doc.doc);
    }
  }
  return s;
}

std::string Simulation::describe_system(const std::string& name, const SystemRegistry& registry) {
  const SystemRegistry::Entry* entry = nullptr;
  for (const auto& e : registry.entries())
    if (e.name == name) entry = &e;
  std::unique_ptr<System> built;
  const System* system = nullptr;
  for (const auto& s : systems_)
    if (s->name() == name) system = s.get();
  const bool observer = name.rfind("observe/", 0) == 0;
  if (!system && observer)
    scene_error("floe describe {}: an observer is built from an [[observable]] table (type = \"{}\"); give --scene with "
                "one (e.g. scenes/paper_case1_3d.toml)", name, name.substr(8));
  if (!system) {  // not in this scene: built on it (its parameters are read, so they are listed)
    auto params = root_->table("system", "parameters of each system").table(name, "parameters of this system");
    SystemArgs args{params, *root_, desc_.info, desc_, registry};
    built = registry.create(name, args, "floe describe");
    system = built.get();
  }
  AccessList access;
  system->declare(access);
  std::string s = fmt::format("{}  [phase {}]\n  {}\n", name, to_string(system->phase()), entry ? entry->doc : "");
  if (const auto d = system->describe(); !d.empty()) s += fmt::format("  on this scene: {}\n", d);
  s += observer ? std::string("parameters (the keys of this scene's [[observable]] tables; key, type and bounds, default, meaning):\n")
                : fmt::format("parameters ([system.\"{}\"] in a scene; key, type and bounds, default, meaning):\n", name);
  const auto& accepted = cfg_->accepted();
  const auto it = accepted.find(observer ? std::string("observable[]") : "system." + name);
  if (it == accepted.end() || it->second.empty()) s += "  (none)\n";
  else
    for (const auto& [key, doc] : it->second)
      s += fmt::format("  {:<22} {:<26} {:<12} {}\n", key, doc.type, doc.fallback.empty() ? "-" : doc.fallback, doc.doc);
  std::string reads, writes;
  for (const auto& a : access.items()) {
    std::string& list = a.write ? writes : reads;
    list += fmt::format("{}{}{}{}", list.empty() ? "" : ", ", a.name, a.resource ? " (resource)" : "",
                        a.optional ? " (if present)" : "");
  }
  s += fmt::format("reads:  {}\nwrites: {}\n", reads.empty() ? "-" : reads, writes.empty() ? "-" : writes);
  return s;
}

}  // namespace engine
