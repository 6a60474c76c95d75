// SPDX-License-Identifier: MIT
#include "engine/run/simulation.hpp"

#include "engine/io/body_writer.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/write_check.hpp"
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

std::atomic<bool> Simulation::stop_requested_{false};

namespace {
// The scene file's text, for checkpoints (a missing file is reported by SceneConfig::load).
std::string file_text(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
}  // namespace

Simulation::Simulation(const std::string& scene_file, const std::vector<std::string>& overrides,
                       const SystemRegistry& registry, bool trace)
    : Simulation(scene_file, overrides, registry, LoadOptions{trace, false, 0.0, {}}) {}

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
  cfg_->set_memory_limit(load.memory_limit_bytes);
  root_ = std::make_unique<ConfigTable>(cfg_, &cfg_->root(), "", "");
  desc_ = read_scene(cfg_, *root_);
  if (load.on_estimate) load.on_estimate(desc_);
  auto& bodies = resources_.emplace<BodyStore>();
  build_particles(desc_, store_, bodies);
  auto& clock = resources_.emplace<Clock>();
  clock.end_time = desc_.end_time;
  resources_.emplace<Observables>();
  resources_.emplace<ObservedTables>();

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
  cfg_->check_unknown_keys();

  std::stable_sort(systems_.begin(), systems_.end(),
                   [](const auto& a, const auto& b) { return a->phase() < b->phase(); });
  std::vector<AccessList> accesses(systems_.size());
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->declare(accesses[i]);
  check_every_read_resource_has_a_writer(accesses);
  // Every declared column exists from the start: the same columns at every step, in every
  // snapshot and in every checkpoint.
  for (const auto& list : accesses)
    for (const auto& a : list.items())
      if (a.create_column) a.create_column(store_);
  std::vector<StepGraph::Node> step_nodes, observe_nodes;
  for (std::size_t i = 0; i < systems_.size(); ++i) {
    auto& s = systems_[i];
    contexts_.push_back(std::make_unique<StepContext>(store_, resources_, desc_.info, diagnostics_, *s, accesses[i]));
    contexts_.back()->set_profiler(&profiler_);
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

void Simulation::setup_once() {
  if (setup_done_) return;
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->setup(*contexts_[i]);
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


StateArchive Simulation::capture() const {
  StateArchive a;
  StateSection meta(a, "meta/");
  meta.put_string("scene_text", scene_text_);
  meta.put_string("scene_file", cfg_->file());
  meta.put_strings("overrides", overrides_);
  meta.put("force", static_cast<std::uint8_t>(force_));
  meta.put("threads", static_cast<int>(oneapi::tbb::this_task_arena::max_concurrency()));
  std::vector<Index> counts;
  for (std::size_t k = 0; k < kParticleKindCount; ++k) counts.push_back(store_.range(static_cast<ParticleKind>(k)).size());
  StateSection(a, "layout/").put_vector("counts", counts);
  StateSection columns(a, "columns/"), info(a, "column_info/");
  for (const auto& [name, col] : store_.columns()) {
    columns.put_bytes(name, col->data(), col->length() * col->value_size());
    info.put_string(name, fmt::format("{} bytes of {}", col->value_size(), col->value_type().name()));
  }
  resources_.save(a);
  for (std::size_t i = 0; i < systems_.size(); ++i) {
    StateSection out(a, "systems/" + labels_[i] + "/");
    systems_[i]->save(out);
  }
  std::vector<std::string> names;
  std::vector<double> values;
  for (const auto& [n, v] : diagnostics_.values()) names.push_back(n), values.push_back(v);
  StateSection diag(a, "diagnostics/");
  diag.put_strings("names", names), diag.put_vector("values", values);
  return a;
}

void Simulation::restore(const StateArchive& archive) {
  setup_once();  // what setup() makes from the scene first; the checkpoint's state then replaces it
  const StateSection root(archive, "");
  std::vector<Index> counts;
  StateSection(archive, "layout/").get_vector("counts", counts);
  for (std::size_t k = 0; k < kParticleKindCount; ++k) {
    const Index built = store_.range(static_cast<ParticleKind>(k)).size();
    if (k >= counts.size() || counts[k] != built)
      throw CheckpointError(fmt::format("it holds {} {} particles; the scene builds {}", k < counts.size() ? counts[k] : -1,
                                        kParticleKindNames[k], built));
  }
  const StateSection columns(archive, "columns/"), info(archive, "column_info/");
  for (const auto& [key, bytes] : archive.entries)
    if (key.rfind("columns/", 0) == 0 && !store_.columns().count(key.substr(8)))
      throw CheckpointError(fmt::format("it holds a column '{}' that this scene's systems do not have", key.substr(8)));
  for (auto& [name, col] : store_.columns()) {
    if (!columns.has(name)) throw CheckpointError(fmt::format("it holds no column '{}', which this scene's systems use", name));
    const std::string expected = fmt::format("{} bytes of {}", col->value_size(), col->value_type().name());
    if (info.get_string(name) != expected)
      throw CheckpointError(fmt::format("its column '{}' holds {}, not {}", name, info.get_string(name), expected));
    const auto& bytes = columns.bytes(name);
    if (bytes.size() != col->length() * col->value_size())
      throw CheckpointError(fmt::format("its column '{}' has {} bytes, not {} (damaged)", name, bytes.size(),
                                        col->length() * col->value_size()));
    if (!bytes.empty()) std::memcpy(col->mutable_data(), bytes.data(), bytes.size());
  }
  auto shared = std::make_shared<StateArchive>(archive);
  resources_.restore(shared);
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->load(StateSection(*shared, "systems/" + labels_[i] + "/"));
  const StateSection diag(archive, "diagnostics/");
  const auto names = diag.get_strings("names");
  std::vector<double> values;
  diag.get_vector("values", values);
  if (values.size() != names.size()) throw CheckpointError("its diagnostics have as many names as values (damaged)");
  std::vector<std::pair<std::string, double>> pairs;
  for (std::size_t i = 0; i < names.size(); ++i) pairs.emplace_back(names[i], values[i]);
  diagnostics_.restore(std::move(pairs));
  resume_ = std::move(shared);
}

std::unique_ptr<Simulation> Simulation::resume(const std::string& dir, const SystemRegistry& registry,
                                               const ResumeOptions& options) {
  const std::string file = options.checkpoint.empty() ? newest_checkpoint(dir) : options.checkpoint;
  StateArchive archive = read_checkpoint(file);
  std::unique_ptr<Simulation> sim;
  try {
    const StateSection meta(archive, "meta/");
    if (meta.has("failed"))
      throw CheckpointError("it holds the state of a step that failed (a post-mortem, not a point to continue from); "
                            "resume from checkpoint.h5, the last good one");
    LoadOptions load = options.load;
    load.force = load.force || meta.get<std::uint8_t>("force") != 0;
    const std::string text = meta.get_string("scene_text");
    sim.reset(new Simulation(SceneConfig::from_string(text, meta.get_string("scene_file")), text,
                             meta.get_strings("overrides"), registry, load));
    sim->restore(archive);
    if (!StateSection(archive, "").has("output/next_output"))
      throw CheckpointError("it holds no output state (damaged)");
  } catch (const CheckpointError& e) {
    throw CheckpointError(fmt::format("{}: {}", file, e.what()));
  }
  const int threads_then = StateSection(archive, "meta/").get<int>("threads");
  const int threads_now = oneapi::tbb::this_task_arena::max_concurrency();
  if (threads_then != threads_now)
    fmt::print(stderr, "floe: note: {} was written by a run on {} threads; this one has {}: the sums are the same to "
                       "round-off, not to the last digit (--threads {} gives the same digits)\n",
               file, threads_then, threads_now, threads_then);
  auto& clock = sim->resources_.get<Clock>();
  if (options.end_time) {
    if (!(*options.end_time > clock.time))
      scene_error("--end-time {}: the checkpoint is at t = {} s (step {}); give a later time", *options.end_time, clock.time,
                  clock.step);
    clock.end_time = *options.end_time;
  }
  sim->desc_.end_time = clock.end_time;
  return sim;
}

RunResult Simulation::run(const RunOptions& opt) {
  namespace fs = std::filesystem;
  RunResult result;
  stop_requested_.store(false);
  auto& clock = resources_.get<Clock>();
  const auto& obs = resources_.get<Observables>();
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_seconds();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  // A resumed run continues the folder's files from where its checkpoint recorded them.
  const std::optional<StateSection> resumed =
      resume_ ? std::optional<StateSection>(StateSection(*resume_, "output/")) : std::nullopt;
  if (resumed) result.resumed_from_step = clock.step;
  first_step_ = clock.step;
  const double time0 = clock.time;

  set_hdf5_error_printing(opt.verbose);
  std::unique_ptr<OutputFolder> folder;  // locked until the run has written its summary
  std::optional<WriteError> write_error;
  std::unique_ptr<SnapshotWriter> snapshots;
  CsvWriter diag_csv, obs_csv;
  std::vector<std::string> diag_columns;
  bool diag_warned = false;
  if (opt.write_files) {
    folder = std::make_unique<OutputFolder>(opt.out_dir, opt.overwrite, resumed.has_value());
    if (!opt.trace_file.empty()) {
      // Checked now, not after the run: a path that cannot be written would lose the trace.
      std::error_code ec;
      const bool was_there = fs::exists(opt.trace_file, ec);
      std::ofstream probe(opt.trace_file, std::ios::app);
      if (!probe || fs::is_directory(opt.trace_file, ec))
        scene_error("--trace '{}': cannot be written; give a file in a writable folder", opt.trace_file);
      probe.close();
      if (!was_there) fs::remove(opt.trace_file, ec);
    }
  }
  setup_once();
  const auto& bodies = resources_.get<BodyStore>();
  std::unique_ptr<BodyWriter> body_series;

  // Output times are compared with a tolerance of a billionth of the output interval (the
  // clock and the output times are sums of different steps); it does not depend on end_time,
  // so a run resumed with another end time meets every output at the same step.
  const double eps = 1e-9 * desc_.output.every;
  double next_output = desc_.output.every, next_snapshot = desc_.output.snapshot_every;
  const double checkpoint_every = opt.checkpoint_every.value_or(desc_.output.checkpoint_every);
  double next_checkpoint = checkpoint_every > 0 ? checkpoint_every : std::numeric_limits<double>::infinity();
  double last_progress = -1.0;

  // The state of the output files, for a checkpoint: with the rest of the run's state, it is all
  // `floe resume` needs to continue the files without a duplicated or a lost row.
  auto take_checkpoint = [&](const std::string& name, bool failed) {
    StateArchive a = capture();
    StateSection out(a, "output/");
    out.put("next_output", next_output), out.put("next_snapshot", next_snapshot);
    out.put("diag_open", static_cast<std::uint8_t>(diag_csv.is_open())), out.put("diag_bytes", diag_csv.bytes());
    out.put_strings("diag_columns", diag_columns);
    out.put("obs_open", static_cast<std::uint8_t>(obs_csv.is_open())), out.put("obs_bytes", obs_csv.bytes());
    out.put("snapshots_open", static_cast<std::uint8_t>(snapshots != nullptr));
    if (snapshots) {
      auto section = out.sub("snapshots");
      snapshots->save(section);
    }
    out.put("bodies_open", static_cast<std::uint8_t>(body_series != nullptr));
    if (body_series) {
      auto section = out.sub("bodies");
      body_series->save(section);
    }
    if (failed) StateSection(a, "meta/").put("failed", std::uint8_t{1});
    write_checkpoint(opt.out_dir, a, name, !failed);
  };

  try {
    if (resumed) {
      next_output = resumed->get<double>("next_output");
      next_snapshot = resumed->get<double>("next_snapshot");
      while (next_checkpoint <= clock.time + eps) next_checkpoint += checkpoint_every;
      if (opt.write_files) {
        if (resumed->get<std::uint8_t>("diag_open")) {
          diag_csv = CsvWriter::resume(opt.out_dir + "/diagnostics.csv", resumed->get<long>("diag_bytes"));
          diag_columns = resumed->get_strings("diag_columns");
        }
        if (resumed->get<std::uint8_t>("obs_open"))
          obs_csv = CsvWriter::resume(opt.out_dir + "/observables.csv", resumed->get<long>("obs_bytes"));
        if (desc_.output.snapshots && resumed->get<std::uint8_t>("snapshots_open"))
          snapshots = std::make_unique<SnapshotWriter>(opt.out_dir, resumed->sub("snapshots"));
        if (resumed->get<std::uint8_t>("bodies_open"))
          body_series = std::make_unique<BodyWriter>(opt.out_dir, resumed->sub("bodies"));
      }
    } else {
      if (opt.write_files && desc_.output.snapshots) {
        snapshots = std::make_unique<SnapshotWriter>(opt.out_dir);
        snapshots->write(store_, clock.time, clock.step);
      }
      if (opt.write_files && bodies.any(BodyMotion::Free)) {
        body_series = std::make_unique<BodyWriter>(opt.out_dir, bodies);
        body_series->write(bodies, clock.time);
      }
    }
    while (clock.time < desc_.end_time - eps && !stop_requested_.load()) {
      step();
      if (resume_) resources_.finish_restore(), resume_.reset();  // every resource has its state now
      diagnostics_.report("fluid_count", static_cast<double>(store_.range(ParticleKind::Fluid).size()));
      if (opt.write_files && (clock.step % desc_.output.diagnostics_every == 0 || clock.step == 1)) {
        if (!diag_csv.is_open()) {
          std::vector<std::string> header{"step", "t", "dt"};
          for (const auto& [n, v] : diagnostics_.values()) header.push_back(n), diag_columns.push_back(n);
          diag_csv = CsvWriter(opt.out_dir + "/diagnostics.csv", header);
        }
        // The columns are fixed by the first row; a diagnostic a system first reports later
        // cannot get a column (the file is already written): say so once, keep rows aligned.
        std::vector<double> row{static_cast<double>(clock.step), clock.time, clock.dt};
        for (const auto& n : diag_columns) row.push_back(diagnostics_.get(n, std::nan("")));
        if (diagnostics_.values().size() > diag_columns.size() && !diag_warned) {
          diag_warned = true;
          for (const auto& [n, v] : diagnostics_.values())
            if (std::find(diag_columns.begin(), diag_columns.end(), n) == diag_columns.end())
              fmt::print(stderr, "floe: diagnostic '{}' was first reported at step {}, after diagnostics.csv's header: "
                                 "it is not in the file (its system should report it from step 1)\n", n, clock.step);
        }
        diag_csv.row(row);
      }
      if (clock.time >= next_output - eps || clock.time >= desc_.end_time - eps) {
        observe();
        if (opt.write_files && !obs.values.empty()) {
          if (!obs_csv.is_open()) {
            std::vector<std::string> header{"t"};
            for (const auto& [n, v] : obs.values) header.push_back(n);
            obs_csv = CsvWriter(opt.out_dir + "/observables.csv", header);
          }
          std::vector<double> row{clock.time};
          for (const auto& [n, v] : obs.values) row.push_back(v);
          obs_csv.row(row);
        }
        auto& tables = resources_.get<ObservedTables>().pending;
        if (opt.write_files)
          for (const auto& tab : tables) {
            CsvWriter w(opt.out_dir + "/" + tab.file, tab.columns);
            for (const auto& r : tab.rows) w.row(r);
            w.close();
          }
        tables.clear();
        if (body_series) body_series->write(bodies, clock.time);
        while (next_output <= clock.time + eps) next_output += desc_.output.every;
      }
      if (snapshots && (clock.time >= next_snapshot - eps || clock.time >= desc_.end_time - eps)) {
        snapshots->write(store_, clock.time, clock.step);
        while (next_snapshot <= clock.time + eps) next_snapshot += desc_.output.snapshot_every;
      }
      // After the outputs of the step: a resumed run starts with the step after this one.
      if (opt.write_files && clock.time >= next_checkpoint - eps && clock.time < desc_.end_time - eps) {
        take_checkpoint("checkpoint.h5", false);
        while (next_checkpoint <= clock.time + eps) next_checkpoint += checkpoint_every;
      }
      if (opt.progress && elapsed() - last_progress > 0.5) {
        last_progress = elapsed();
        const double rate = (clock.time - time0) / std::max(elapsed(), 1e-9);
        const double eta = (desc_.end_time - clock.time) / std::max(rate, 1e-12);
        fmt::print(stderr, "\r  t = {:.4f} / {:.4f} s   step {}   {:.1f} steps/s   ETA {:02d}:{:02d}:{:02d}   ",
                   clock.time, desc_.end_time, clock.step,
                   static_cast<double>(clock.step - first_step_) / std::max(elapsed(), 1e-9), static_cast<int>(eta / 3600),
                   static_cast<int>(std::fmod(eta / 60, 60)), static_cast<int>(std::fmod(eta, 60)));
      }
    }
    if (stop_requested_.load()) {
      result.status = "interrupted";
      // Stopped by a signal: the state at the end of the last whole step, for `floe resume`.
      if (opt.write_files) take_checkpoint("checkpoint.h5", false);
    } else if (opt.write_files && checkpoint_every > 0) {
      take_checkpoint("checkpoint.h5", false);  // the end: `floe resume DIR --end-time T` runs it further
    }
  } catch (const NumericalError& e) {
    result.status = "failed";
    result.error = e.what();
    // The state the failure left, for a post-mortem (never resumed: checkpoint.h5 stays the
    // last good point). Best effort: the failure is the message, whatever happens here.
    if (opt.write_files && checkpoint_every > 0) try {
        take_checkpoint("checkpoint.failed.h5", true);
      } catch (const std::exception&) {
      }
  } catch (const WriteError& e) {
    result.status = "write_failed";
    result.error = e.what();
    write_error = e;
  }
  if (opt.progress) fmt::print(stderr, "\n");
  result.wall_s = elapsed();
  // A write that fails after the run stopped: the first failure leads (a numerical failure
  // stays the run's status and message; the failed write is added to it).
  auto note_write_failure = [&](const WriteError& e) {
    if (result.status == "failed" || write_error) {
      result.error += fmt::format("; then a write failed too: {}", e.what());
    } else {
      result.status = "write_failed", result.error = e.what(), write_error = e;
    }
  };
  if (opt.write_files) {
    // The files are closed (and the closes checked: a full disk can fail one) before the
    // summary, so "done" in summary.json means every file was written whole.
    try {
      if (result.status != "done" && result.status != "write_failed" && snapshots)
        snapshots->write(store_, clock.time, clock.step);  // post-mortem
      if (snapshots) snapshots->close();
      if (body_series) body_series->close();
      diag_csv.close();
      obs_csv.close();
    } catch (const WriteError& e) {
      note_write_failure(e);
    }
    try {
      write_summary(opt.out_dir + "/summary.json", result, result.wall_s, process_cpu_seconds() - cpu0);
    } catch (const WriteError& e) {
      note_write_failure(e);
    }
    if (!opt.trace_file.empty()) profiler_.write_chrome_trace(opt.trace_file);
  }
  if (result.status == "failed") throw NumericalError(result.error);
  if (write_error) throw *write_error;  // the first failed write, naming its own file
  return result;
}

namespace {
std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o + "\"";
}
std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "null"; }
}  // namespace

void Simulation::write_summary(const std::string& path, const RunResult& r, double wall_s, double cpu_s) const {
  const auto& clock = resources_.get<Clock>();
  const auto& obs = resources_.get<Observables>();
  const int threads = oneapi::tbb::this_task_arena::max_concurrency();
  std::string s = "{\n";
  s += fmt::format("  \"scene\": {},\n  \"file\": {},\n  \"dimension\": {},\n  \"spacing_m\": {},\n", json_string(desc_.info.name),
                   json_string(desc_.info.file), desc_.info.dimension, json_number(desc_.info.spacing));
  s += fmt::format("  \"status\": {},\n", json_string(r.status));
  if (r.resumed_from_step >= 0) s += fmt::format("  \"resumed_from_step\": {},\n", r.resumed_from_step);
  if (!r.error.empty()) s += fmt::format("  \"error\": {},\n", json_string(r.error));
  s += "  \"particles\": {";
  for (std::size_t k = 0; k < kParticleKindCount; ++k)
    s += fmt::format("{}\"{}\": {}", k ? ", " : "", kParticleKindNames[k], store_.range(static_cast<ParticleKind>(k)).size());
  s += fmt::format(", \"total\": {}}},\n", store_.size());
  // Rates count the steps this process computed (a resumed run's earlier steps took other time).
  const double psteps = static_cast<double>(store_.size()) * static_cast<double>(clock.step - first_step_);
  s += fmt::format("  \"steps\": {},\n  \"simulated_time_s\": {},\n  \"wall_time_s\": {},\n  \"threads\": {},\n", clock.step,
                   json_number(clock.time), json_number(wall_s), threads);
  s += fmt::format("  \"particle_steps_per_s\": {},\n", json_number(psteps / std::max(wall_s, 1e-12)));
  s += fmt::format("  \"core_us_per_particle_step\": {},\n",
                   json_number(psteps > 0 ? 1e6 * wall_s * threads / psteps : 0.0));
  s += fmt::format("  \"cpu_utilisation\": {},\n", json_number(cpu_s / std::max(wall_s * threads, 1e-12)));
  {
    // Peak resident memory of the process so far (Linux reports ru_maxrss in KiB).
    rusage usage{};
    const long kib = getrusage(RUSAGE_SELF, &usage) == 0 ? usage.ru_maxrss : 0;
    s += fmt::format("  \"peak_rss_bytes\": {},\n  \"peak_rss_bytes_per_particle\": {},\n", 1024L * kib,
                     json_number(store_.size() ? 1024.0 * static_cast<double>(kib) / static_cast<double>(store_.size()) : 0.0));
  }
  s += fmt::format("  \"tasks_per_s\": {},\n", json_number(static_cast<double>(profiler_.tasks()) / std::max(wall_s, 1e-12)));
  s += fmt::format("  \"graph\": {{\"nodes\": {}, \"edges\": {}, \"critical_path\": {}}},\n", step_graph_->nodes().size(),
                   step_graph_->edges().size(), step_graph_->critical_path_length());
  s += "  \"systems\": [\n";
  const auto& stats = profiler_.stats();
  for (std::size_t i = 0; i < stats.size(); ++i) {
    const auto& st = stats[i];
    s += fmt::format("    {{\"name\": {}, \"calls\": {}, \"total_s\": {}, \"mean_s\": {}, \"share\": {}}}{}\n", json_string(st.name),
                     st.calls, json_number(st.total_s), json_number(st.calls ? st.total_s / static_cast<double>(st.calls) : 0.0),
                     json_number(profiler_.step_seconds() > 0 ? st.total_s / profiler_.step_seconds() : 0.0),
                     i + 1 < stats.size() ? "," : "");
  }
  s += "  ],\n  \"observables\": {";
  for (std::size_t i = 0; i < obs.values.size(); ++i)
    s += fmt::format("{}\n    {}: {}", i ? "," : "", json_string(obs.values[i].first), json_number(obs.values[i].second));
  s += obs.values.empty() ? "}\n}\n" : "\n  }\n}\n";
  // Written beside it and renamed: summary.json is whole or absent, never a 0-byte file.
  const std::string tmp = path + ".tmp";
  errno = 0;
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  check_write(f != nullptr, tmp, "opening for writing");
  const bool written = std::fwrite(s.data(), 1, s.size(), f) == s.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) std::remove(tmp.c_str());
  check_write(written && closed, path, "writing");
  check_write(std::rename(tmp.c_str(), path.c_str()) == 0, path, "replacing");
}

std::string Simulation::describe() const {
  std::string s = fmt::format("scene '{}' ({}), {}D, l0 = {} m, end_time = {} s\n", desc_.info.name, desc_.info.file,
                              desc_.info.dimension, desc_.info.spacing, desc_.end_time);
  s += "built:";
  for (std::size_t k = 0; k < kParticleKindCount; ++k)
    s += fmt::format(" {} {}", store_.range(static_cast<ParticleKind>(k)).size(), kParticleKindNames[k]);
  s += fmt::format(" ({} in all)\n", store_.size());
  for (const auto& n : desc_.notes) s += "  " + n + "\n";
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

}  // namespace engine
