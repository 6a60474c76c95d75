// SPDX-License-Identifier: MIT
/// @file The floe command line: run, check, graph, systems.
/// Exit codes: 0 done, 1 numerical failure, 2 input error (scene, key, value, file).
#include "engine/run/simulation.hpp"
#include "systems/register_builtin.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>

namespace {

void on_interrupt(int) { engine::Simulation::request_stop(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"floe: fully Lagrangian MPS fluid and DEM floes on a task graph"};
  app.require_subcommand(1);
  std::string scene, out_dir = "out", trace;
  std::vector<std::string> overrides;
  int threads = 0;
  bool quiet = false, force = false;

  auto* run = app.add_subcommand("run", "run a scene to its end_time");
  run->add_option("scene", scene, "scene file (.toml)")->required();
  run->add_option("--out", out_dir, "output directory (default: out)");
  run->add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  run->add_option("--set", overrides, "override a scene key, KEY=VALUE (e.g. spacing=0.004)");
  run->add_option("--trace", trace, "write a Chrome-trace file of the tasks");
  run->add_flag("--quiet", quiet, "no progress line and no table");
  run->add_flag("--force", force, "run even if the estimate exceeds this machine's memory or 1e8 steps");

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

  auto* list = app.add_subcommand("systems", "list the registered systems");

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
      fmt::print(stderr, "floe: unknown subcommand '{}'; accepted: {} (floe --help)\n", word, names);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  if (list->parsed()) {
    for (const auto& e : registry.entries()) fmt::print("{:<26} [{}] {}\n", e.name, engine::to_string(e.phase), e.doc);
    return 0;
  }

  std::unique_ptr<oneapi::tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                          static_cast<std::size_t>(threads));
  try {
    engine::LoadOptions load;
    load.trace = !trace.empty();
    load.force = force;
    if (check->parsed() || (run->parsed() && !quiet))
      load.on_estimate = [](const engine::SceneDescription& d) {
        const auto& e = d.estimate;
        fmt::print("particles: ~{:.0f} estimated from the lattice counts\n", e.particles);
        auto size = [](double b) { return b < 1e9 ? fmt::format("{:.3g} MB", b / 1e6) : fmt::format("{:.3g} GB", b / 1e9); };
        fmt::print("memory: ~{} estimated ({:.0f} bytes a particle); this process may use {}\n", size(e.bytes),
                   engine::SceneDescription::kEstimatedBytesPerParticle,
                   e.machine_bytes > 0 ? size(e.machine_bytes) : std::string("(unknown)"));
        std::fflush(stdout);  // seen before a long build
      };
    engine::Simulation sim(scene, overrides, registry, load);
    if (check->parsed()) {
      fmt::print("{}", sim.describe());
      fmt::print("ok\n");
      return 0;
    }
    if (keys->parsed()) {
      fmt::print("{}", sim.keys());
      return 0;
    }
    if (graph->parsed()) {
      fmt::print("{}", sim.dot());
      return 0;
    }
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    std::signal(SIGHUP, on_interrupt);  // a closed terminal: stop cleanly, with summary.json
    engine::RunOptions opt;
    opt.out_dir = out_dir;
    opt.trace_file = trace;
    opt.progress = !quiet && isatty(STDERR_FILENO);
    if (!quiet)
      fmt::print("floe: {} ({}D, {} particles) -> {}/\n", sim.scene().info.name, sim.scene().info.dimension,
                 sim.store().size(), out_dir);
    const auto r = sim.run(opt);
    if (!quiet) {
      fmt::print("{}", sim.profiler().table());
      fmt::print("{}: {} steps in {:.2f} s wall; summary in {}/summary.json\n", r.status,
                 sim.resources().get<engine::Clock>().step, r.wall_s, out_dir);
    }
    return r.status == "interrupted" ? 130 : 0;
  } catch (const engine::SceneError& e) {
    fmt::print(stderr, "floe: input error: {}\n", e.what());
    return 2;
  } catch (const engine::NumericalError& e) {
    fmt::print(stderr, "floe: numerical failure: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "floe: error: {}\n", e.what());
    return 1;
  }
}
