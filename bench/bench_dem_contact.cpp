// SPDX-License-Identifier: MIT
// Cost of the rigid-body contact: outer steps of the resting 3 x 3 array (scenes/
// dem_array9_rest_3d.toml, 9 floes on the floor, every bottom particle in contact) after it
// has settled, at two spacings (4x the pairs at half the spacing). Counters: pairs in contact,
// sub-steps per step, and s_per_pair_substep = step time / (sub-steps x pairs), the cost of
// one contact sub-step per contact pair including the sub-cycle's Newton-Euler and particle
// placement. A falling floe with no contact gives the floor: one sub-step and no pair work.
#include "bench/bench_common.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_Array9Rest_step(benchmark::State& state) {
  const double spacing = 1e-4 * static_cast<double>(state.range(0));
  auto sim = floe_bench::scene("dem_array9_rest_3d.toml", {fmt::format("spacing={}", spacing)});
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < 0.02) sim->step();
  double substeps = 0, pairs = 0;
  for (auto _ : state) {
    sim->step();
    substeps += sim->diagnostics().get("dem_substeps");
    pairs += sim->diagnostics().get("dem_pairs");
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["pairs"] = pairs / it;
  state.counters["substeps"] = substeps / it;
  state.counters["particles"] = static_cast<double>(sim->store().size());
  // time per step / (sub-steps x pairs per step): seconds per pair-sub-step
  state.counters["s_per_pair_substep"] =
      benchmark::Counter(substeps / it * pairs / it, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_FreeFall_step(benchmark::State& state) {
  auto sim = floe_bench::scene("dem_drop_3d.toml", {});
  for (auto _ : state) {
    sim->step();
    if (sim->diagnostics().get("dem_substeps") > 1) state.SkipWithError("the floe touched the floor");
  }
  state.counters["substeps"] = sim->diagnostics().get("dem_substeps");
}

BENCHMARK(BM_Array9Rest_step)->ArgName("spacing_0.1mm")->Arg(50)->Arg(25)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FreeFall_step)->Iterations(400)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
