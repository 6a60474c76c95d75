// SPDX-License-Identifier: MIT
// One and two threads give the same result: the neighbour lists are built in a fixed order and
// every reduction is deterministic, so the runs agree to round-off (in practice bit for bit).
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <oneapi/tbb/global_control.h>

#include <tuple>

using namespace engine;

namespace {
struct State {
  std::vector<Vec3> pos;
  std::vector<double> pressure;
};
State run_with(int threads, int steps) {
  oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  auto sim = floe_test::load_scene("no_blocks_dry_2d.toml", {"spacing=0.005"});
  for (int i = 0; i < steps; ++i) sim->step();
  return {sim->store().column<Position>(), sim->store().column<systems::Pressure>()};
}
}  // namespace

TEST_CASE("Threads.one_and_two_threads_agree_to_round_off") {
  const State one = run_with(1, 300), two = run_with(2, 300);
  REQUIRE(one.pos.size() == two.pos.size());
  double dx = 0.0, dp = 0.0, pmax = 0.0;
  for (std::size_t i = 0; i < one.pos.size(); ++i) {
    dx = std::max(dx, (one.pos[i] - two.pos[i]).norm());
    dp = std::max(dp, std::abs(one.pressure[i] - two.pressure[i]));
    pmax = std::max(pmax, std::abs(one.pressure[i]));
  }
  CHECK(pmax > 100.0);  // the flow has developed a real pressure field
  CHECK(dx < 1e-12);
  CHECK(dp < 1e-9 * pmax);
}

// The same with floes in contact: the 2D paper case 1 at 5 mm through the release, while the
// blocks hit the bed and each other (fluid, coupling and contact together), and the first
// 0.2 s of the 100-floe pile (thousands of pairs: the DEM slot loops run in parallel blocks).
// Contact forces are summed per body in slot order, so the bodies agree to round-off as well.
TEST_CASE("Threads.one_and_two_threads_agree_with_floes_in_contact") {
  struct Run {
    std::vector<Vec3> pos;
    std::vector<engine::Body> bodies;
    double pairs_seen = 0.0;
  };
  auto run = [](int threads, const std::string& scene, const std::vector<std::string>& overrides) {
    oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    auto sim = floe_test::load_scene(scene, overrides);
    auto& clock = sim->resources().get<Clock>();
    Run r;
    while (clock.time < clock.end_time - 1e-12) {
      sim->step();
      r.pairs_seen = std::max(r.pairs_seen, sim->diagnostics().get("dem_pairs", 0.0));
    }
    r.pos = sim->store().column<Position>();
    r.bodies = sim->resources().get<BodyStore>().bodies;
    return r;
  };
  for (const auto& [scene, overrides, pairs] :
       {std::tuple<std::string, std::vector<std::string>, double>{"paper_case1_2d.toml", {"spacing=0.005", "end_time=0.5"}, 1.0},
        std::tuple<std::string, std::vector<std::string>, double>{"dem_pile_3d.toml", {"end_time=0.2"}, 50.0}}) {
    CAPTURE(scene);
    const Run one = run(1, scene, overrides), two = run(2, scene, overrides);
    CHECK(one.pairs_seen >= pairs);  // the floes did touch
    REQUIRE(one.pos.size() == two.pos.size());
    double dx = 0.0, dv = 0.0;
    for (std::size_t i = 0; i < one.pos.size(); ++i) dx = std::max(dx, (one.pos[i] - two.pos[i]).norm());
    for (std::size_t b = 0; b < one.bodies.size(); ++b) {
      dx = std::max(dx, (one.bodies[b].com - two.bodies[b].com).norm());
      dv = std::max(dv, (one.bodies[b].velocity - two.bodies[b].velocity).norm());
      dv = std::max(dv, (floe_test::contact(one.bodies[b]).force - floe_test::contact(two.bodies[b]).force).norm());
    }
    MESSAGE(fmt::format("{}: most pairs in contact {}; largest difference: position {:.2e} m, body velocity or contact force {:.2e}",
                        scene, one.pairs_seen, dx, dv));
    CHECK(dx < 1e-12);
    CHECK(dv < 1e-9);
  }
}
