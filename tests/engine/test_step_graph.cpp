// SPDX-License-Identifier: MIT
#include "engine/graph/step_graph.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <mutex>

using namespace engine;

namespace {
struct A { static constexpr std::string_view kName = "a"; };
struct B { static constexpr std::string_view kName = "b"; };
struct C { static constexpr std::string_view kName = "c"; };

AccessList access_of(std::initializer_list<std::string_view> r, std::initializer_list<std::string_view> w) {
  AccessList l;
  // Build through the public API with resource tags of the right names.
  for (auto n : r) {
    if (n == "a") l.read<A>();
    if (n == "b") l.read<B>();
    if (n == "c") l.read<C>();
  }
  for (auto n : w) {
    if (n == "a") l.write<A>();
    if (n == "b") l.write<B>();
    if (n == "c") l.write<C>();
    if (n == "structural") l.write<Structural>();
  }
  return l;
}

bool has_edge(const std::vector<GraphEdge>& e, int from, int to) {
  return std::any_of(e.begin(), e.end(), [&](const GraphEdge& x) { return x.from == from && x.to == to; });
}
}  // namespace

TEST_CASE("FlowBuilder.read_after_write_orders") {
  // 0 writes a; 1 reads a  =>  0 -> 1
  const auto e = derive_edges({access_of({}, {"a"}), access_of({"a"}, {})});
  REQUIRE(e.size() == 1);
  CHECK(has_edge(e, 0, 1));
  CHECK(e[0].resources == std::vector<std::string>{"a"});
}

TEST_CASE("FlowBuilder.readers_of_one_write_run_side_by_side") {
  //      ┌► 1 (reads a)
  //  0 ──┤
  //      └► 2 (reads a)
  const auto e = derive_edges({access_of({}, {"a"}), access_of({"a"}, {}), access_of({"a"}, {})});
  CHECK(e.size() == 2);
  CHECK(has_edge(e, 0, 1));
  CHECK(has_edge(e, 0, 2));
  CHECK_FALSE(has_edge(e, 1, 2));
}

TEST_CASE("FlowBuilder.write_after_read_waits_for_every_reader") {
  // 0 reads a, 1 reads a, 2 writes a  =>  0 -> 2, 1 -> 2
  const auto e = derive_edges({access_of({"a"}, {}), access_of({"a"}, {}), access_of({}, {"a"})});
  CHECK(e.size() == 2);
  CHECK(has_edge(e, 0, 2));
  CHECK(has_edge(e, 1, 2));
}

TEST_CASE("FlowBuilder.write_after_write_orders_and_unrelated_data_gives_no_edge") {
  const auto e = derive_edges({access_of({}, {"a"}), access_of({}, {"b"}), access_of({}, {"a"})});
  CHECK(e.size() == 1);
  CHECK(has_edge(e, 0, 2));
}

TEST_CASE("FlowBuilder.transitive_edges_are_dropped") {
  // 0 writes a; 1 reads a writes b; 2 reads a and b: 0->2 is implied by 0->1->2.
  const auto e = derive_edges({access_of({}, {"a"}), access_of({"a"}, {"b"}), access_of({"a", "b"}, {})});
  CHECK(e.size() == 2);
  CHECK(has_edge(e, 0, 1));
  CHECK(has_edge(e, 1, 2));
  CHECK_FALSE(has_edge(e, 0, 2));
}

TEST_CASE("FlowBuilder.structural_change_is_a_barrier") {
  // 0 writes a, 1 writes b (independent), 2 reorders, 3 writes c: 0,1 -> 2 -> 3
  const auto e = derive_edges({access_of({}, {"a"}), access_of({}, {"b"}), access_of({}, {"structural"}), access_of({}, {"c"})});
  CHECK(has_edge(e, 0, 2));
  CHECK(has_edge(e, 1, 2));
  CHECK(has_edge(e, 2, 3));
  CHECK(e.size() == 3);
}

namespace {
/// A system that records when it ran, for the graph-execution test.
class Recorder final : public System {
 public:
  Recorder(std::string name, AccessList access, std::vector<std::string>& log, std::mutex& m)
      : name_(std::move(name)), access_(std::move(access)), log_(log), m_(m) {}
  std::string_view name() const override { return name_; }
  Phase phase() const override { return Phase::Predict; }
  void declare(AccessList& a) const override { a = access_; }
  void run(StepContext&) override {
    std::lock_guard l(m_);
    log_.push_back(name_);
  }

 private:
  std::string name_;
  AccessList access_;
  std::vector<std::string>& log_;
  std::mutex& m_;
};

/// The engine-side state a StepContext needs, empty, plus the log the Recorders write.
struct World {
  ParticleStore store;
  ResourceStore res;
  SceneInfo info;
  Diagnostics diag;
  std::vector<std::string> log;
  std::mutex m;
  World() { res.emplace<Clock>(); }
  std::unique_ptr<StepContext> context(const System& s) {
    AccessList a;
    s.declare(a);
    return std::make_unique<StepContext>(store, res, info, diag, s, a);
  }
};
}  // namespace

TEST_CASE("StepGraph.runs_each_system_once_per_step_in_dependency_order") {
  for (int threads : {1, 2, 4}) {
    CAPTURE(threads);
    oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    World w;
    auto& log = w.log;
    std::vector<std::unique_ptr<System>> sys;
    sys.push_back(std::make_unique<Recorder>("w", access_of({}, {"a"}), log, w.m));
    sys.push_back(std::make_unique<Recorder>("r1", access_of({"a"}, {"b"}), log, w.m));
    sys.push_back(std::make_unique<Recorder>("r2", access_of({"a"}, {"c"}), log, w.m));
    sys.push_back(std::make_unique<Recorder>("end", access_of({"b", "c"}, {}), log, w.m));
    std::vector<std::unique_ptr<StepContext>> ctx;
    std::vector<StepGraph::Node> nodes;
    for (auto& s : sys) {
      ctx.push_back(w.context(*s));
      nodes.push_back({s.get(), ctx.back().get(), -1});
    }
    StepGraph g(std::move(nodes), nullptr);
    CHECK(g.critical_path_length() == 3);
    for (int step = 0; step < 3; ++step) {
      log.clear();
      g.run();
      REQUIRE(log.size() == 4);
      CHECK(log.front() == "w");
      CHECK(log.back() == "end");
    }
  }
}

namespace {
struct Undeclared : Component<double> {
  static constexpr std::string_view kName = "undeclared";
  static constexpr std::string_view kUnits = "1";
};
}  // namespace

TEST_CASE("StepContext.refuses_access_that_was_not_declared") {
  World w;
  Recorder s("reader", access_of({"a"}, {}), w.log, w.m);
  auto ctx_ptr = w.context(s);
  auto& ctx = *ctx_ptr;
  CHECK_THROWS_WITH_AS(ctx.read<Undeclared>(), doctest::Contains("reads 'undeclared' without declaring it"),
                       std::logic_error);
  CHECK_THROWS_AS(ctx.resource_mut<A>(), std::logic_error);  // declared read-only
  CHECK_NOTHROW(ctx.resource<A>());
}

TEST_CASE("Pipeline.builds_only_the_systems_a_scene_needs") {
  const auto still = floe_test::load_scene("hydrostatic_2d.toml");
  const auto names = still->system_names();
  CHECK(std::find(names.begin(), names.end(), "mps/pressure_poisson") != names.end());
  CHECK(std::find(names.begin(), names.end(), "motion/prescribed") == names.end());  // no gate
  for (const auto& n : names) CHECK(n.rfind("dem/", 0) != 0);                          // no rigid bodies

  const auto gated = floe_test::load_scene("no_blocks_dry_2d.toml", {"spacing=0.01"});
  const auto g = gated->system_names();
  CHECK(std::find(g.begin(), g.end(), "motion/prescribed") != g.end());
}

TEST_CASE("StepGraph.edges_of_the_mps_step_follow_the_declarations") {
  const auto sim = floe_test::load_scene("hydrostatic_2d.toml");
  const auto& graph = sim->step_graph();
  auto index = [&](std::string_view name) {
    for (std::size_t i = 0; i < graph.nodes().size(); ++i)
      if (graph.nodes()[i].system->name() == name) return static_cast<int>(i);
    return -1;
  };
  const auto& e = graph.edges();
  // The PPE reads the free-surface flags; the gradient reads the pressure; correction the gradient.
  CHECK(has_edge(e, index("mps/free_surface"), index("mps/pressure_poisson")));
  CHECK(has_edge(e, index("mps/pressure_poisson"), index("mps/pressure_gradient")));
  CHECK(has_edge(e, index("mps/pressure_gradient"), index("mps/correction")));
  // Every edge carries the names that caused it, and each of them is declared by both ends.
  for (const auto& edge : e) {
    REQUIRE_FALSE(edge.resources.empty());
    const auto& from = graph.nodes()[static_cast<std::size_t>(edge.from)].context->access();
    const auto& to = graph.nodes()[static_cast<std::size_t>(edge.to)].context->access();
    for (const auto& r : edge.resources) {
      if (r == Structural::kName) continue;
      CHECK(from.find(r) != nullptr);
      CHECK(to.find(r) != nullptr);
    }
  }
}
