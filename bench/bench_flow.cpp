// SPDX-License-Identifier: MIT
// Each system of the MPS step on a stored state of the flow, against the machine's memory
// bandwidth: how far each one is from its floor.
//
//   bench/make_flow_state.sh 0.005 0.3 /tmp/case1_5mm     # paper_case1_3d in the surge
//   FLOE_FLOW_STATE=/tmp/case1_5mm build/bench/bench_flow --benchmark_min_time=1
//
// The state is a run folder with a checkpoint (floe resume's). Before every timed call the
// store's columns are put back as the checkpoint left them (untimed), so every call sees the
// same flow: a system that moves particles does not drift the state, and the PPE starts from
// the checkpoint's pressure (its warm start in a run), not from its own solution.
//
// Floor: a traffic model counts the bytes each system must move once per call (every array it
// reads or writes streamed once, at its element size; gathers through the neighbour list
// counted once per particle, as if the cache held every neighbour) and divides them by the
// machine's bandwidth, measured first by a STREAM triad on both cores (bytes counted as STREAM
// does: 24 per element, the write-allocate read not counted, as the model does not count it
// either). `x_floor` = measured / floor: 1 is the floor, and a real loop that gathers
// neighbours from memory cannot reach it. The model is in trafficModel() below; bench/README.md
// ("Distance from the floor") gives the figures.
#include "bench/bench_common.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/mps.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/mps/pressure_poisson.hpp"
#include "systems/neighbour/cell_list.hpp"

#include <benchmark/benchmark.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

using engine::as_size;

/// The stored flow, loaded once, and a copy of every column to put back before each call.
struct Flow {
  std::unique_ptr<engine::Simulation> sim;
  std::map<std::string, std::vector<unsigned char>> columns;
  std::string error;

  static Flow& get() {
    static Flow flow = [] {
      Flow f;
      const char* dir = std::getenv("FLOE_FLOW_STATE");
      if (!dir) {
        f.error = "set FLOE_FLOW_STATE to a run folder with a checkpoint (bench/make_flow_state.sh makes one)";
        return f;
      }
      try {
        f.sim = engine::Simulation::resume(dir, floe_bench::registry());
        f.sim->step();  // builds the list and every resource from the restored state
        for (const auto& [name, col] : f.sim->store().columns()) {
          const auto* p = static_cast<const unsigned char*>(col->data());
          f.columns[name].assign(p, p + col->length() * col->value_size());
        }
      } catch (const std::exception& e) {
        f.error = e.what();
      }
      return f;
    }();
    return flow;
  }
  void put_back() {
    for (auto& [name, col] : sim->store().columns()) {
      const auto& bytes = columns.at(name);
      std::memcpy(col->mutable_data(), bytes.data(), bytes.size());
    }
  }
  engine::StepGraph::Node node(std::string_view name) const {
    for (const auto& n : sim->step_graph().nodes())
      if (n.system->name() == name) return n;
    throw std::runtime_error("the stored scene runs no system " + std::string(name));
  }
};

/// STREAM triad a = b + s c on both cores, over arrays far larger than the caches [GB/s, as
/// STREAM counts: 24 bytes an element]. Median of 7 passes.
double stream_triad_gbps() {
  static const double gbps = [] {
    const std::size_t n = std::size_t{1} << 25;  // 3 x 256 MB
    std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
    std::vector<double> seconds;
    for (int pass = 0; pass < 8; ++pass) {
      const auto t0 = std::chrono::steady_clock::now();
      oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, 1 << 16), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) a[i] = b[i] + 3.0 * c[i];
      });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (pass > 0) seconds.push_back(s);  // the first pass faults the pages in
    }
    std::sort(seconds.begin(), seconds.end());
    benchmark::DoNotOptimize(a.data());
    return 24.0 * static_cast<double>(n) / seconds[seconds.size() / 2] / 1e9;
  }();
  return gbps;
}

void BM_StreamTriad(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(stream_triad_gbps());
  state.counters["GBps"] = stream_triad_gbps();
}
BENCHMARK(BM_StreamTriad)->Iterations(1)->Unit(benchmark::kMillisecond);

/// Bytes `name` must move once per call on this state (see the file's comment).
double traffic_model(const Flow& flow, std::string_view name) {
  const auto& store = flow.sim->store();
  const double n = static_cast<double>(store.size());
  const double fluid = static_cast<double>(store.range(systems::ParticleKind::Fluid).size());
  const auto& list = flow.sim->resources().get<systems::NeighbourList>();
  const auto& inter = flow.sim->resources().get<systems::Interactions>();
  const double e = static_cast<double>(list.entries), i = static_cast<double>(inter.entries);
  const double rows = static_cast<double>(list.rows());
  constexpr double vec = 24, real = 8, idx = 4, row = 12;  // Vec3, double, index, a row's offset + count
  if (name == "neighbour/cell_list")  // positions in, the build's positions out, cell keys, the list
    return 2 * vec * n + 2 * idx * n + idx * e + row * rows;
  if (name == "mps/number_density")  // the list and positions in; the pairs inside r_e and n_i out
    return idx * e + row * rows + vec * n + (idx + real) * i + row * rows + real * n;
  if (name == "mps/free_surface")  // pairs, positions, n_i in; the flag out
    return (idx + real) * i + row * rows + vec * n + real * n + 1 * n;
  if (name == "mps/prediction")  // the list, positions, velocities in; velocity, position, acceleration out
    return idx * e + row * rows + 2 * vec * n + 3 * vec * fluid;
  if (name == "mps/collision")  // the list, positions, velocities in; position, velocity, their change out
    return idx * e + row * rows + 2 * vec * n + 3 * vec * fluid;
  if (name == "mps/pressure_gradient")  // pairs, positions, pressure in; the gradient out
    return (idx + real) * i + row * rows + vec * n + real * n + vec * fluid;
  if (name == "mps/correction")  // gradient, velocity, position in and out
    return 5 * vec * fluid;
  if (name == "mps/pressure_poisson") {
    const auto* ppe = dynamic_cast<const systems::mps::PressurePoisson*>(flow.sim->find_system(std::string(name)));
    const auto a = ppe->assembled_system();
    const auto& amg = ppe->preconditioner();
    const double m = static_cast<double>(a.diag.size()), nnz = static_cast<double>(a.cols.size());
    // Assembly: the pairs in, the CSR and the AMG's float copy out, the row numbering both ways.
    const double assembly = (idx + real) * i + row * rows + 2 * idx * n + (idx + real) * nnz + 4 * nnz + 4 * real * m;
    // Setup per level: the matrix read twice (count, fill), A P written, then read twice.
    double setup = 0, cycle = 0;
    for (int l = 0; l < amg.levels(); ++l) {
      const double ml = static_cast<double>(amg.size(l)), el = static_cast<double>(amg.entries(l));
      const double apl = static_cast<double>(amg.ap_entries(l));
      setup += 2 * 8 * el + 3 * 8 * apl + 16 * ml;
      // V-cycle: one residual over the matrix, one pass over A P, ~14 float vectors of the level.
      cycle += 8 * el + 8 * apl + 14 * 4 * ml;
    }
    // CG per iteration: A p (CSR in double), the update pass, the direction, and the cycle.
    const double iteration = (idx + real) * nnz + 3 * real * m + 6 * real * m + 3 * real * m + cycle;
    return assembly + setup + iteration * static_cast<double>(ppe->iterations()) + 2 * real * m;
  }
  return 0.0;
}

void system_in_flow(benchmark::State& state, const char* name) {
  Flow& flow = Flow::get();
  if (!flow.error.empty()) {
    state.SkipWithError(flow.error.c_str());
    for (auto _ : state) {
    }
    return;
  }
  const auto node = flow.node(name);
  auto* cells = dynamic_cast<systems::neighbour::CellList*>(node.system);
  auto& list = flow.sim->resources().get<systems::NeighbourList>();
  double iterations = 0, seconds = 0;
  for (auto _ : state) {
    state.PauseTiming();
    flow.put_back();
    if (cells) list.builds = 1;  // the build alone (the sort every 8th build would reorder the store)
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    if (cells)
      cells->build(*node.context);  // run() would skip the build while the skin holds
    else
      node.system->run(*node.context);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (std::string_view(name) == "mps/pressure_poisson") iterations += flow.sim->diagnostics().get("ppe_iterations");
  }
  if (cells) {  // the other systems' pairs were built for the stored order: build them again
    flow.put_back();
    cells->build(*node.context);
  }
  const double bytes = traffic_model(flow, name);
  state.counters["particles"] = static_cast<double>(flow.sim->store().size());
  state.counters["model_MB"] = bytes / 1e6;
  state.counters["GBps"] = benchmark::Counter(bytes / 1e9, benchmark::Counter::kIsIterationInvariantRate);
  const double floor_s = bytes / (stream_triad_gbps() * 1e9);
  state.counters["floor_ms"] = 1e3 * floor_s;
  state.counters["x_floor"] = seconds / static_cast<double>(state.iterations()) / floor_s;
  if (iterations > 0) state.counters["ppe_iters"] = iterations / static_cast<double>(state.iterations());
}

#define FLOE_FLOW_BENCH(fn, name)                                  \
  void fn(benchmark::State& s) { system_in_flow(s, name); }        \
  BENCHMARK(fn)->UseRealTime()->Unit(benchmark::kMillisecond)

FLOE_FLOW_BENCH(BM_Flow_CellList_build, "neighbour/cell_list");
FLOE_FLOW_BENCH(BM_Flow_NumberDensity, "mps/number_density");
FLOE_FLOW_BENCH(BM_Flow_FreeSurface, "mps/free_surface");
FLOE_FLOW_BENCH(BM_Flow_Prediction, "mps/prediction");
FLOE_FLOW_BENCH(BM_Flow_Collision, "mps/collision");
FLOE_FLOW_BENCH(BM_Flow_PressurePoisson, "mps/pressure_poisson");
FLOE_FLOW_BENCH(BM_Flow_PressureGradient, "mps/pressure_gradient");
FLOE_FLOW_BENCH(BM_Flow_Correction, "mps/correction");

}  // namespace

BENCHMARK_MAIN();
