// SPDX-License-Identifier: MIT
// Full steps of the 3D dam break (scenes/bench_dam1610_3d.toml) at several sizes, through the
// task graph and serially in priority order. The flow is advanced 0.05 s first so the PPE works on
// a moving flow, not on the first (trivial) steps. Counters: particles, core-us per
// particle-step, PPE iterations per step.
#include "bench/bench_common.hpp"
#include "systems/components/particle_kind.hpp"

#include <benchmark/benchmark.h>
#include <oneapi/tbb/info.h>

namespace {

void step_bench(benchmark::State& state, bool graph) {
  const double spacing = 1e-4 * static_cast<double>(state.range(0));  // argument in 0.1 mm
  auto sim = floe_bench::scene("bench_dam1610_3d.toml", {fmt::format("spacing={}", spacing)});
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < 0.05) sim->step();
  double iters = 0;
  for (auto _ : state) {
    if (graph) {
      sim->step();
    } else {
      clock.dt = 0.0;
      const_cast<engine::StepGraph&>(sim->step_graph()).run_serial();
      clock.time += clock.dt;
      ++clock.step;
    }
    iters += sim->diagnostics().get("ppe_iterations");
  }
  const double n = static_cast<double>(sim->store().size());
  state.counters["particles"] = n;
  state.counters["fluid"] = static_cast<double>(sim->store().range(systems::ParticleKind::Fluid).size());
  state.counters["ppe_iters"] = iters / static_cast<double>(state.iterations());
  state.counters["particle_steps_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["core_us_per_particle_step"] = benchmark::Counter(
      n / (1e6 * oneapi::tbb::info::default_concurrency()), benchmark::Counter::kIsIterationInvariantRate |
                                                                benchmark::Counter::kInvert);
}

void BM_DamBreak3D_step_graph(benchmark::State& s) { step_bench(s, true); }
void BM_DamBreak3D_step_serial_order(benchmark::State& s) { step_bench(s, false); }

// 0.01 m ~ 90k particles (13.5k fluid), 0.007 ~ 190k (39k), 0.005 ~ 400k (108k).
BENCHMARK(BM_DamBreak3D_step_graph)->ArgName("spacing_0.1mm")->Arg(100)->Arg(70)->Arg(50)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DamBreak3D_step_serial_order)->ArgName("spacing_0.1mm")->Arg(100)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
