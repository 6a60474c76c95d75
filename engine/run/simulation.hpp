// SPDX-License-Identifier: MIT
#pragma once
/// @file A loaded scene with its systems and graphs, and the time loop.
///
/// Loading: parse the scene (+ --set overrides), build particles, instantiate the systems the
/// scene needs (its explicit list, else its solver's pipeline, plus one observe/<type> per
/// observable), reject any key nobody read, and build two graphs: the step graph (every
/// non-observe system) and the observe graph (run at output times only).
#include "engine/core/error.hpp"
#include "engine/graph/step_graph.hpp"
#include "engine/parallel/communicator.hpp"
#include "engine/profile/profiler.hpp"
#include "engine/scene/scene.hpp"
#include "engine/store/state.hpp"
#include "engine/registry/registry.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace engine {

class RunFiles;

struct RunOptions {
  std::string out_dir = "out";
  std::string trace_file;  ///< empty: no trace
  bool progress = false;   ///< one updating line on stderr
  bool write_files = true;
  bool overwrite = false;  ///< --overwrite: remove an earlier run's files from out_dir first
  bool verbose = false;    ///< --verbose: HDF5's own error stack on failures
  /// --checkpoint-every: simulated seconds between checkpoints (nullopt: the scene's
  /// [output] checkpoint_every; 0: none but the one written when the run is stopped).
  std::optional<double> checkpoint_every;
};

/// How a scene is loaded (the command line's choices).
struct LoadOptions {
  bool trace = false;  ///< record every task for --trace
  bool force = false;  ///< --force: run what the resource checks refuse (memory, step count)
  double memory_limit_bytes = 0.0;  ///< memory the estimate plans for (0: the machine's)
  /// Called once the scene is read and its particle count estimated, before any particle is
  /// built, so a long build is announced with its size (floe check / run print it).
  std::function<void(const SceneDescription&)> on_estimate;
  bool ensemble = false;  ///< floe ensemble: resolve the [[ensemble.vary]] keys (SceneConfig::set_resolve_ensemble)
  /// A run over several processes (the MPI build's slabs); null: one process holds every particle.
  std::shared_ptr<Distribution> distribution;
};

/// How a run ended; summary.json's `status` holds its name (to_string).
enum class RunStatus { Done, Failed, Interrupted, WriteFailed };
const char* to_string(RunStatus s);  ///< done | failed (numerical) | interrupted | write_failed

struct RunResult {
  RunStatus status = RunStatus::Done;
  std::string error;
  double wall_s = 0.0;
  long resumed_from_step = -1;  ///< the checkpoint's step when the run was resumed, else -1
};

/// How `floe resume` continues a run.
struct ResumeOptions {
  std::string checkpoint;           ///< a checkpoint file (empty: the newest in the folder)
  std::optional<double> end_time;   ///< --end-time: run to this time instead of the scene's [s]
  LoadOptions load;
};

class Simulation {
 public:
  /// The last checkpoint of a run is taken this many of its largest steps before end_time,
  /// before the steps fitted to end there (Clock::kStepsFittedToEnd).
  static constexpr double kStepsBeforeEnd = 25;
  /// Loads a scene file; throws SceneError for any bad input.
  Simulation(const std::string& scene_file, const std::vector<std::string>& overrides, const SystemRegistry& registry,
             bool trace = false);
  Simulation(const std::string& scene_file, const std::vector<std::string>& overrides, const SystemRegistry& registry,
             const LoadOptions& load);
  /// Loads a scene given as text (tests); `name` stands in for the file name in messages.
  static std::unique_ptr<Simulation> from_string(const std::string& text, const std::string& name,
                                                 const std::vector<std::string>& overrides,
                                                 const SystemRegistry& registry, const LoadOptions& load = {});

  /// Continues the run in `dir` from its newest checkpoint (or options.checkpoint): the scene
  /// is the one stored in the checkpoint. Throws CheckpointError for a checkpoint that cannot
  /// be used, SceneError for a bad --end-time. run() then appends to the folder's files.
  static std::unique_ptr<Simulation> resume(const std::string& dir, const SystemRegistry& registry,
                                            const ResumeOptions& options = {});
  /// The whole state of the run now (every column, checkpointed resource and system state,
  /// the scene text): what a checkpoint holds, less the output files' positions. The particle
  /// columns and the neighbour list are borrowed, not copied (StateArchive::borrowed): write
  /// the archive before the next step.
  StateArchive capture() const;
  /// Puts a captured state back (after setup); throws CheckpointError naming what differs.
  /// Consumes the archive: its entries move into the run (the columns into the store), so a
  /// resume holds one copy of the state, not two.
  void restore(StateArchive& archive);

  /// Runs to end_time. A NumericalError is caught, recorded in the result and summary, a final
  /// snapshot is written, then it is rethrown.
  RunResult run(const RunOptions& options);
  /// Advances one step (tests, benchmarks).
  void step();
  /// Runs the observe graph now (tests).
  void observe();

  std::string describe() const;  ///< for `floe check`
  std::string dot() const;       ///< for `floe graph`
  std::string keys() const;      ///< every accepted key, its type, default and meaning (`floe keys`)
  /// One system as the registry and this scene know it (`floe describe`): phase, doc, the
  /// parameters of its [system."<name>"] table with type, default and meaning, what it reads
  /// and writes. A system this scene does not run is built on it for the purpose.
  std::string describe_system(const std::string& name, const SystemRegistry& registry);

  ParticleStore& store() { return store_; }
  ResourceStore& resources() { return resources_; }
  const SceneDescription& scene() const { return desc_; }
  const StepGraph& step_graph() const { return *step_graph_; }
  Profiler& profiler() { return profiler_; }
  std::vector<std::string> system_names() const;
  /// The running instance of system `name` (null when the scene does not run it).
  const System* find_system(const std::string& name) const;
  Diagnostics& diagnostics() { return diagnostics_; }
  const Communicator& communicator() const { return *comm_; }  ///< the ranks the run is spread over

  /// Asks a running loop to stop after the current step (safe from a signal handler).
  static void request_stop() { stop_requested_.store(true); }

 private:
  Simulation(std::shared_ptr<SceneConfig> cfg, std::string scene_text, const std::vector<std::string>& overrides,
             const SystemRegistry& registry, const LoadOptions& load);
  /// When run() began: its wall clock, the process's CPU seconds and the simulated time.
  struct RunStart {
    std::chrono::steady_clock::time_point wall;
    double cpu_s = 0.0;
    double time = 0.0;
    double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(); }
  };
  /// run()'s time loop: steps to end_time or a stop, writing the outputs and checkpoints as due.
  void run_steps(const RunOptions& opt, RunFiles& files, RunResult& result, const RunStart& start);
  /// run()'s close: the files closed and checked, then summary.json and the trace (rank 0).
  void finish_run(const RunOptions& opt, RunFiles& files, RunResult& result, std::optional<WriteError>& write_error,
                  const RunStart& start);
  /// Writes DIR/`name`: the whole state (capture()) and where `files` stand. On several ranks
  /// every rank writes its own file (collective). `failed`: a post-mortem, never resumed.
  void take_checkpoint(const std::string& dir, const RunFiles& files, const std::string& name, bool failed);
  void write_summary(const std::string& path, const RunResult& r, double wall_s, double cpu_s,
                     const std::vector<double>& particles) const;
  void restore_layout_on_ranks(const StateSection& layout, const std::vector<Index>& counts);
  void setup_once();
  static void check_trace_file(const std::string& path);
  void print_progress(const Clock& clock, double wall_s, double time0) const;
  void check_every_read_resource_has_a_writer(const std::vector<AccessList>& accesses) const;

  std::string scene_text_;               ///< the scene file's text as loaded (checkpoints keep it)
  std::string run_id_;                   ///< the run's id (engine/io/output_manifest.hpp): fresh in run(), or the checkpoint's
  std::vector<std::string> overrides_;   ///< the --set overrides it was loaded with
  bool force_ = false;
  std::vector<std::string> labels_;      ///< per system: its name, or observe/<type>[<observable>]
  std::shared_ptr<const StateArchive> resume_;  ///< the checkpoint a resumed run continues
  std::shared_ptr<SceneConfig> cfg_;
  std::unique_ptr<ConfigTable> root_;
  SceneDescription desc_;
  ParticleStore store_;
  ResourceStore resources_;
  Diagnostics diagnostics_;
  Profiler profiler_;
  std::vector<std::unique_ptr<System>> systems_;
  std::vector<std::unique_ptr<StepContext>> contexts_;
  std::unique_ptr<StepGraph> step_graph_, observe_graph_;
  bool setup_done_ = false;
  std::shared_ptr<Distribution> distribution_;          ///< null on one process
  const Communicator* comm_ = &serial_communicator();   ///< the distribution's, or the serial one
  long first_step_ = 0;  ///< the step this process's run() started from (0, or a checkpoint's)
  static std::atomic<bool> stop_requested_;
};

}  // namespace engine
