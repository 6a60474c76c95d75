// SPDX-License-Identifier: MIT
// Cost of the task graph itself: empty systems in a chain, a fan-out and a diamond, at 1 and 2
// threads. This says how small a system may be before it should merge with a neighbour.
#include "engine/graph/step_graph.hpp"

#include <benchmark/benchmark.h>
#include <oneapi/tbb/global_control.h>

#include <memory>

namespace {

template <int N>
struct Token {
  static constexpr std::string_view kName = N == 0 ? "t0" : N == 1 ? "t1" : N == 2 ? "t2" : "t3";
};

class Empty final : public engine::System {
 public:
  Empty(std::string n, engine::AccessList a) : name_(std::move(n)), access_(std::move(a)) {}
  std::string_view name() const override { return name_; }
  engine::Phase phase() const override { return engine::Phase::Predict; }
  void declare(engine::AccessList& a) const override { a = access_; }
  void run(engine::StepContext&) override { benchmark::ClobberMemory(); }

 private:
  std::string name_;
  engine::AccessList access_;
};

struct Harness {
  engine::ParticleStore store;
  engine::ResourceStore res;
  engine::SceneInfo info;
  engine::Diagnostics diag;
  std::vector<std::unique_ptr<engine::System>> systems;
  std::vector<std::unique_ptr<engine::StepContext>> ctx;
  std::unique_ptr<engine::StepGraph> graph;
  void build() {
    res.emplace<engine::Clock>();
    std::vector<engine::StepGraph::Node> nodes;
    for (auto& s : systems) {
      engine::AccessList a;
      s->declare(a);
      ctx.push_back(std::make_unique<engine::StepContext>(store, res, info, diag, *s, a));
      nodes.push_back({s.get(), ctx.back().get(), -1});
    }
    graph = std::make_unique<engine::StepGraph>(std::move(nodes), nullptr);
  }
};

void run(benchmark::State& state, Harness& h) {
  oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(1)));
  h.build();
  for (auto _ : state) h.graph->run();
  state.counters["tasks_per_s"] = benchmark::Counter(static_cast<double>(h.systems.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Graph_chain(benchmark::State& state) {
  Harness h;
  for (int i = 0; i < state.range(0); ++i)
    h.systems.push_back(std::make_unique<Empty>(std::string("s").append(std::to_string(i)), engine::AccessList().write<Token<0>>()));
  run(state, h);
}

void BM_Graph_fan_out(benchmark::State& state) {
  Harness h;
  h.systems.push_back(std::make_unique<Empty>("source", engine::AccessList().write<Token<0>>()));
  for (int i = 0; i < state.range(0); ++i)
    h.systems.push_back(std::make_unique<Empty>(std::string("r").append(std::to_string(i)), engine::AccessList().read<Token<0>>()));
  run(state, h);
}

void BM_Graph_diamond(benchmark::State& state) {
  Harness h;
  for (int layer = 0; layer < state.range(0); ++layer) {
    h.systems.push_back(std::make_unique<Empty>("a", engine::AccessList().write<Token<0>>()));
    h.systems.push_back(std::make_unique<Empty>("b", engine::AccessList().read<Token<0>>().write<Token<1>>()));
    h.systems.push_back(std::make_unique<Empty>("c", engine::AccessList().read<Token<0>>().write<Token<2>>()));
    h.systems.push_back(std::make_unique<Empty>("d", engine::AccessList().read<Token<1>>().read<Token<2>>().write<Token<3>>()));
  }
  run(state, h);
}

BENCHMARK(BM_Graph_chain)->ArgNames({"systems", "threads"})->Args({10, 1})->Args({10, 2})->UseRealTime();
BENCHMARK(BM_Graph_fan_out)->ArgNames({"readers", "threads"})->Args({10, 1})->Args({10, 2})->UseRealTime();
BENCHMARK(BM_Graph_diamond)->ArgNames({"layers", "threads"})->Args({3, 1})->Args({3, 2})->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
