// SPDX-License-Identifier: MIT
/// @file The floe command line: run, resume, ensemble, report, check, graph, keys, systems, describe.
/// Exit codes: 0 done, 1 numerical failure or failed write, 2 input error (scene, key, value,
/// file, an output folder that cannot be used, a checkpoint that cannot be resumed), 130
/// interrupted.
#include "engine/core/print.hpp"
#include "engine/io/write_check.hpp"
#include "engine/run/simulation.hpp"
#include "systems/register_builtin.hpp"
#include "systems/scene/floe_shape.hpp"
#include "tools/floe/ensemble.hpp"
#include "tools/floe/report.hpp"
#ifdef FLOE_MPI
#include "tools/floe/decompose.hpp"
#include "engine/parallel/decomposition.hpp"
#include "systems/parallel/register_parallel.hpp"

#include <mpi.h>
#endif

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <memory>
#include <optional>

namespace {

void on_interrupt(int) {
  engine::Simulation::request_stop();
  floe_cli::request_ensemble_stop();
}

/// Ctrl-C, a kill and a closed terminal all stop cleanly: a checkpoint and summary.json.
void install_stop_handlers() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  std::signal(SIGHUP, on_interrupt);
}

/// Transparent huge pages for the particle columns, neighbour lists and matrices. Debian's
/// kernels give them only to memory that asks (THP "madvise" mode), and glibc's malloc asks only
/// when told at start-up (the glibc.malloc.hugetlb tunable), so floe runs itself again once with
/// it set. Why: a 3D run at l0 = 2 mm gathers neighbours across windows of several MB, beyond
/// what the TLB covers in 4 KB pages (bench/README.md, "Huge pages"). A GLIBC_TUNABLES that
/// already names glibc.malloc.hugetlb (=0 turns this off) is left as it is.
void rerun_with_huge_pages(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string value = tunables ? tunables : "";
  if (value.find("glibc.malloc.hugetlb") != std::string::npos) return;
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);  // valgrind shows the client here
  if (n <= 0) return;
  self[n] = '\0';
  value += value.empty() ? "glibc.malloc.hugetlb=1" : ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv(self, argv);  // returns only if it failed: go on with 4 KB pages
}

/// This process's rank in a run on several (MPI build); input errors, which every rank finds
/// alike, are printed by rank 0 only.
int g_rank = 0;
/// A write failed: an HDF5 file whose flush failed (a full disk) cannot be closed, and HDF5's
/// shutdown at exit would crash on it; main then ends the process without that shutdown.
bool g_write_failed = false;

/// Runs a subcommand and turns what it throws into floe's exit codes (see the file's comment),
/// with one message on stderr.
template <class Body>
int exit_code_of(Body&& body) {
  try {
    return body();
  } catch (const engine::SceneError& e) {
    if (g_rank == 0) engine::print_stderr("floe: input error: {}\n", e.what());
    return 2;
  } catch (const engine::CheckpointError& e) {
    if (g_rank == 0) engine::print_stderr("floe: cannot resume: {}\n", e.what());
    return 2;
  } catch (const engine::EnvironmentError& e) {
    if (g_rank == 0) engine::print_stderr("floe: environment error: {}\n", e.what());
    return 2;
  } catch (const engine::NumericalError& e) {
    engine::print_stderr("floe: numerical failure: {}\n", e.what());
    return 1;
  } catch (const engine::WriteError& e) {
    engine::print_stderr("floe: write failed: {}\n", e.what());
    g_write_failed = true;
    return 1;
  } catch (const std::exception& e) {
    engine::print_stderr("floe: error: {}\n", e.what());
    return 1;
  }
}

#ifdef FLOE_MPI
/// MPI for the whole process (the MPI build): initialised first, finalised at every return.
struct MpiSession {
  // Serialized: the step graph's systems call MPI from whichever worker thread runs them, one
  // at a time (they all write the Communication token, engine/parallel/communicator.hpp).
  MpiSession(int& argc, char**& argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED)
      engine::print_stderr("floe: warning: this MPI library gives thread level {} (< MPI_THREAD_SERIALIZED)\n", provided);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
#endif

}  // namespace

/// Before anything is opened: stdin, stdout and stderr closed by the caller (`2>&-`) are opened
/// on /dev/null, so that the first file floe opens never takes their number (a message would
/// land in a data file); and a file-size limit (`ulimit -f`) fails a write with EFBIG, reported
/// as a failed write naming the file, instead of killing floe by SIGXFSZ.
void guard_standard_streams() {
  for (int fd = 0; fd <= 2; ++fd)
    if (::fcntl(fd, F_GETFD) == -1) {
      const int null = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
      if (null >= 0 && null != fd) ::dup2(null, fd), ::close(null);
    }
  std::signal(SIGXFSZ, SIG_IGN);
}

int main(int argc, char** argv) {
  guard_standard_streams();
  rerun_with_huge_pages(argv);
#ifdef FLOE_MPI
  MpiSession mpi(argc, argv);
#endif
  CLI::App app{"floe: fully Lagrangian MPS fluid and DEM floes on a task graph"};
  app.require_subcommand(1);
  std::string scene, out_dir = "out";
  std::optional<std::string> trace;  // given empty: refused, not taken for "none"
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false, force = false, overwrite = false, verbose = false;
  std::optional<double> checkpoint_every, end_time;
  std::string resume_dir;
  std::optional<std::string> checkpoint_file;

  auto* run = app.add_subcommand("run", "run a scene to its end_time");
  run->add_option("scene", scene, "scene file (.toml)")->required();
  run->add_option("--out", out_dir, "output directory (default: out)");
  run->add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  run->add_option("--set", overrides, "override a scene key, KEY=VALUE (e.g. spacing=0.004)");
  run->add_option("--trace", trace, "write a Chrome-trace file of the tasks");
  run->add_flag("--quiet", quiet, "no progress line and no table");
  run->add_flag("--overwrite", overwrite, "--out holds an earlier run: remove its files (*.csv, *.h5, *.xmf, *.json) first");
  run->add_flag("--verbose", verbose, "on a failed write, also print HDF5's own error stack");
  run->add_flag("--force", force, "run even if the estimate exceeds this machine's memory or 1e8 steps");
  run->add_option("--checkpoint-every", checkpoint_every,
                  "simulated seconds between checkpoints DIR/checkpoint.h5 (default: [output] checkpoint_every; 0: none "
                  "but the one written when the run is stopped)")
      ->check(CLI::NonNegativeNumber);

  auto* resume = app.add_subcommand("resume", "continue a stopped or killed run from its newest checkpoint");
  resume->add_option("dir", resume_dir, "the run's output folder (its --out)")->required();
  resume->add_option("--end-time", end_time, "run to this simulated time [s] instead of the scene's end_time")
      ->check(CLI::PositiveNumber);
  resume->add_option("--checkpoint", checkpoint_file, "resume from this checkpoint file (default: DIR/checkpoint.h5)");
  resume->add_option("--threads", threads, "worker threads (the same count gives the same digits)")->check(CLI::Range(1, 1024));
  resume->add_option("--checkpoint-every", checkpoint_every, "simulated seconds between checkpoints (default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  resume->add_flag("--quiet", quiet, "no progress line and no table");
  resume->add_flag("--verbose", verbose, "on a failed write, also print HDF5's own error stack");
  resume->add_flag("--force", force, "resume even if the run to --end-time needs more than 1e8 steps");

  floe_cli::EnsembleOptions ens;
  long ens_seed = 0;
  auto* ensemble = app.add_subcommand("ensemble", "run N members of a scene, each perturbed as its [ensemble] table says");
  ensemble->add_option("scene", ens.scene, "scene file (.toml) with [[ensemble.vary]] tables")->required();
  ensemble->add_option("--members", ens.members, "how many (default: [ensemble] members)")->check(CLI::Range(1L, 100000L));
  auto* seed_option = ensemble->add_option("--seed", ens_seed, "seed of the draws (default: [ensemble] seed)")
                          ->check(CLI::Range(0L, 9007199254740992L));
  ensemble->add_option("--jobs", ens.jobs, "members at a time (default: one per two cores)")->check(CLI::Range(1, 256));
  ensemble->add_option("--out", ens.out_dir, "the ensemble's folder: a run folder per member, ensemble.csv, ensemble.json")
      ->required();
  ensemble->add_option("--set", ens.overrides, "override a scene key for every member, KEY=VALUE");
  ensemble->add_option("--only", ens.only, "vary only this key (repeatable): a one-at-a-time sensitivity");
  ensemble->add_flag("--dry-run", ens.dry_run, "prove the bounds and print each member's --set list; run nothing");
  ensemble->add_flag("--quiet", ens.quiet, "print nothing but errors");

  auto* check = app.add_subcommand("check", "validate a scene and print the systems and graph it builds");
  check->add_option("scene", scene, "scene file (.toml)")->required();
  check->add_option("--set", overrides, "override a scene key, KEY=VALUE");
  check->add_flag("--force", force, "accept a scene whose estimate exceeds this machine's memory or 1e8 steps");

  auto* graph = app.add_subcommand("graph", "print the step graph of a scene in DOT");
  graph->add_option("scene", scene, "scene file (.toml)")->required();
  graph->add_option("--set", overrides, "override a scene key, KEY=VALUE");

  auto* keys = app.add_subcommand("keys", "list every key a scene accepts: type, default, meaning");
  keys->add_option("scene", scene, "scene file (.toml)")->required();
  keys->add_option("--set", overrides, "override a scene key, KEY=VALUE");

  auto* list = app.add_subcommand("systems", "list the registered systems, floe shapes and scene primitives");

#ifdef FLOE_MPI
  floe_cli::DecomposeOptions dec;
  auto* decompose = app.add_subcommand("decompose", "(MPI) split a scene over the ranks of mpirun: slabs, halos, balance");
  decompose->add_option("scene", scene, "scene file (.toml)")->required();
  decompose->add_option("--set", overrides, "override a scene key, KEY=VALUE");
  decompose->add_option("--axis", dec.axis, "cut slabs along x (0), y (1) or z (2)")->check(CLI::Range(0, 2));
  decompose->add_option("--weights", dec.weights, "balance weight of one particle of each kind, in kind order (default: 1 each)")
      ->delimiter(',');
  decompose->add_option("--width", dec.width, "halo width [m] (default: the neighbour list's halo width, 1.5 cut-offs)")
      ->check(CLI::NonNegativeNumber);
  decompose->add_option("--threads", threads, "worker threads per rank (default: all cores)")->check(CLI::Range(1, 1024));
#endif

  floe_cli::ReportOptions rep;
  auto* report = app.add_subcommand("report", "write DIR/report.html: one page for a run or an ensemble (what ran, profile, "
                                              "diagnostics, observables, bodies, profiles, frames)");
  report->add_option("dir", rep.dir, "the run's or the ensemble's folder (its --out)")->required();
  report->add_option("--frames", rep.frames, "particle frames on the page (default 4; 0: none)")->check(CLI::Range(0, 50));

  std::string system_name;
  auto* describe = app.add_subcommand("describe", "one system: phase, doc, parameters (type, bounds, default), reads, writes");
  describe->add_option("system", system_name, "a registered system (floe systems lists them)")->required();
  describe->add_option("--scene", scene, "read its parameters against this scene (default: a built-in 3D scene)");
  describe->add_option("--set", overrides, "override a scene key, KEY=VALUE");

  // A first word that is no subcommand: name it and list the subcommands (CLI11 alone would only
  // say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    bool known = false;
    std::string names;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == word;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      engine::print_stderr("floe: unknown subcommand '{}'; accepted: {} (floe --help)\n", word, names);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  engine::set_hdf5_error_printing(verbose);  // HDF5's own stack only for --verbose (it prints by default)
  auto refuse_empty = [](const char* flag, const std::optional<std::string>& value, const char* what) {
    if (value && value->find_first_not_of(" \t") == std::string::npos) {
      engine::print_stderr("floe: input error: {} '{}': an empty path; give {}\n", flag, *value, what);
      return true;
    }
    return false;
  };
  if (refuse_empty("--trace", trace, "the file to write the task trace to (or leave --trace out)") ||
      refuse_empty("--checkpoint", checkpoint_file, "a checkpoint file (or leave --checkpoint out: DIR/checkpoint.h5)") ||
      (out_dir.find_first_not_of(" \t") == std::string::npos &&
       (engine::print_stderr("floe: input error: --out '{}': an empty path; give the folder to write the run to\n", out_dir),
        true)))
    return 2;

  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  std::shared_ptr<engine::Distribution> distribution;
#ifdef FLOE_MPI
  // `run`, `resume` and `decompose` take several ranks; the other commands (ensemble, check, ...)
  // would be N copies of one command.
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  if (ranks > 1 && !decompose->parsed() && !run->parsed() && !resume->parsed()) {
    if (g_rank == 0)
      engine::print_stderr("floe: {} on {} ranks: only `floe run`, `floe resume` and `floe decompose` run on several ranks; "
                         "run it on one\n",
                 app.get_subcommands().front()->get_name(), ranks);
    return 2;
  }
  systems::register_parallel(registry);
  if (ranks > 1 && (run->parsed() || resume->parsed())) {
    // Slabs along x, the direction a dam break carries its water (docs/scaling.md).
    distribution = std::make_shared<engine::parallel::SlabDistribution>(MPI_COMM_WORLD, 0, std::vector<double>{});
    if (g_rank != 0) quiet = true;
  }
#endif
  if (report->parsed()) return floe_cli::run_report(rep);
  if (list->parsed()) {
    for (const auto& e : registry.entries()) engine::print_stdout("{:<26} [{}] {}\n", e.name, engine::to_string(e.phase), e.doc);
    engine::print_stdout("\nfloe shapes ([[floe]] shape = \"...\"):\n");
    if (const auto* shapes = registry.find_extension<systems::scene::FloeShapes>())
      for (const auto& e : shapes->entries()) engine::print_stdout("{:<26} {}\n", e.name, e.doc);
    engine::print_stdout("\nscene primitives ([[<name>]] tables, read and built in this order):\n");
    for (const auto& e : registry.primitives()) engine::print_stdout("{:<26} {}\n", e.name, e.doc);
    return 0;
  }

  if (ensemble->parsed()) {
    if (*seed_option) ens.seed = static_cast<std::uint64_t>(ens_seed);
    ens.argv0 = argv[0];
    install_stop_handlers();
    return exit_code_of([&] { return floe_cli::run_ensemble(ens, registry); });
  }

  std::unique_ptr<oneapi::tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                          engine::as_size(threads));
  const int code = exit_code_of([&]() -> int {
    engine::LoadOptions load;
    load.distribution = distribution;
    load.trace = trace.has_value();
    load.force = force;
    if (check->parsed() || (run->parsed() && !quiet))
      load.on_estimate = [](const engine::SceneDescription& d) {
        const auto& e = d.estimate;
        engine::print_stdout("particles: ~{:.0f} estimated from the lattice counts\n", e.particles);
        auto size = [](double b) { return b < 1e9 ? fmt::format("{:.3g} MB", b / 1e6) : fmt::format("{:.3g} GB", b / 1e9); };
        engine::print_stdout("memory: ~{} estimated ({:.0f} bytes a particle); this process may use {}\n", size(e.bytes),
                   engine::SceneDescription::kEstimatedBytesPerParticle,
                   e.machine_bytes > 0 ? size(e.machine_bytes) : std::string("(unknown)"));
        std::fflush(stdout);  // seen before a long build
      };
    std::unique_ptr<engine::Simulation> owned;
    if (describe->parsed()) {
      if (!registry.contains(system_name)) {
        std::string names;
        for (const auto& e : registry.entries()) names += (names.empty() ? "" : ", ") + e.name;
        engine::print_stderr("floe: describe: no system '{}'; registered: {}\n", system_name, names);
        return 2;
      }
      owned = scene.empty() ? engine::Simulation::from_string(systems::reference_scene(), "(built-in reference scene)",
                                                               overrides, registry, load)
                            : std::make_unique<engine::Simulation>(scene, overrides, registry, load);
      engine::print_stdout("{}", owned->describe_system(system_name, registry));
      return 0;
    }
    if (resume->parsed()) {
      engine::ResumeOptions ro;
      ro.checkpoint = checkpoint_file.value_or("");
      ro.end_time = end_time;
      ro.load = load;
      owned = engine::Simulation::resume(resume_dir, registry, ro);
      out_dir = resume_dir;
    } else {
      owned = std::make_unique<engine::Simulation>(scene, overrides, registry, load);
    }
    engine::Simulation& sim = *owned;
    if (check->parsed()) {
      engine::print_stdout("{}", sim.describe());
      engine::print_stdout("ok\n");
      return 0;
    }
    if (keys->parsed()) {
      engine::print_stdout("{}", sim.keys());
      return 0;
    }
    if (graph->parsed()) {
      engine::print_stdout("{}", sim.dot());
      return 0;
    }
#ifdef FLOE_MPI
    if (decompose->parsed()) return floe_cli::run_decompose(sim, dec);
#endif
    install_stop_handlers();
    engine::RunOptions opt;
    opt.out_dir = out_dir;
    opt.trace_file = trace.value_or("");
    opt.overwrite = overwrite;
    opt.verbose = verbose;
    opt.progress = !quiet && isatty(STDERR_FILENO);
    opt.checkpoint_every = checkpoint_every;
    if (!quiet) {
      const auto& clock = sim.resources().get<engine::Clock>();
      engine::print_stdout("floe: {} ({}D, {} particles) -> {}/{}\n", sim.scene().info.name, sim.scene().info.dimension,
                 sim.store().size(), out_dir,
                 resume->parsed() ? fmt::format(" (resumed at step {}, t = {:.6g} s, to {:.6g} s)", clock.step, clock.time,
                                                clock.end_time)
                                  : std::string());
    }
    const auto r = sim.run(opt);
    if (!quiet) {
      engine::print_stdout("{}", sim.profiler().table());
      engine::print_stdout("{}: {} steps in {:.2f} s wall; summary in {}/summary.json\n", engine::to_string(r.status),
                 sim.resources().get<engine::Clock>().step, r.wall_s, out_dir);
    }
    return r.status == engine::RunStatus::Interrupted ? 130 : 0;
  });
#ifdef FLOE_MPI
  // A failure on one rank of a run leaves the others waiting in their next message: end them
  // all (input errors are found by every rank alike, before any message, and a stop by a signal
  // is agreed on by the ranks, which all wrote their checkpoint: those return normally).
  if (ranks > 1 && code != 0 && code != 2 && code != 130) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  if (g_write_failed) {
    // Every file floe could close is closed and summary.json written; skip only the library
    // shutdown that would crash on the file the disk could not take (exit 1, not a SIGSEGV).
    std::fflush(stdout), std::fflush(stderr);
    std::_Exit(code);
  }
  return code;
}
