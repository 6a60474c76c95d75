// SPDX-License-Identifier: MIT
// Each system of the MPS step on its own, in particles per second, over a range of sizes: a 3D
// water column (hydrostatic_3d.toml resized by spacing) advanced 20 steps, then one system run
// repeatedly (the cell list is forced to rebuild each time). Systems that move particles run on a
// state that drifts slowly; the PPE is timed from a zero pressure each time (its warm-started
// cost inside real steps is in bench_scene_step).
#include "bench/bench_common.hpp"
#include "systems/components/mps.hpp"
#include "systems/neighbour/cell_list.hpp"

#include <benchmark/benchmark.h>

namespace {

engine::StepGraph::Node find(engine::Simulation& sim, std::string_view name) {
  for (const auto& n : sim.step_graph().nodes())
    if (n.system->name() == name) return n;
  throw std::runtime_error("no system " + std::string(name));
}

void system_bench(benchmark::State& state, const char* name, bool cold = false) {
  const double spacing = 1e-4 * static_cast<double>(state.range(0));
  auto sim = floe_bench::scene("hydrostatic_3d.toml", {fmt::format("spacing={}", spacing)});
  for (int i = 0; i < 20; ++i) sim->step();
  auto node = find(*sim, name);
  auto& pressure = sim->store().column<systems::Pressure>();
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      std::fill(pressure.begin(), pressure.end(), 0.0);
      state.ResumeTiming();
    }
    if (auto* cells = dynamic_cast<systems::neighbour::CellList*>(node.system))
      cells->build(*node.context);  // run() would skip the build while the skin holds
    else
      node.system->run(*node.context);
  }
  const double n = static_cast<double>(sim->store().size());
  state.counters["particles"] = n;
  state.counters["particles_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  if (std::string_view(name) == "mps/pressure_poisson") state.counters["ppe_iters"] = sim->diagnostics().get("ppe_iterations");
}

#define FLOE_SYSTEM_BENCH(fn, name, ...)                                                      \
  void fn(benchmark::State& s) { system_bench(s, name, ##__VA_ARGS__); }                      \
  BENCHMARK(fn)->ArgName("spacing_0.1mm")->Arg(50)->Arg(33)->Arg(25)->UseRealTime()->Unit(benchmark::kMillisecond)

FLOE_SYSTEM_BENCH(BM_CellList_build, "neighbour/cell_list");
FLOE_SYSTEM_BENCH(BM_Prediction_run, "mps/prediction");
FLOE_SYSTEM_BENCH(BM_Collision_run, "mps/collision");
FLOE_SYSTEM_BENCH(BM_NumberDensity_run, "mps/number_density");
FLOE_SYSTEM_BENCH(BM_FreeSurface_run, "mps/free_surface");
FLOE_SYSTEM_BENCH(BM_PressurePoisson_from_zero, "mps/pressure_poisson", true);
FLOE_SYSTEM_BENCH(BM_PressureGradient_run, "mps/pressure_gradient");
FLOE_SYSTEM_BENCH(BM_Correction_run, "mps/correction");

}  // namespace

BENCHMARK_MAIN();
