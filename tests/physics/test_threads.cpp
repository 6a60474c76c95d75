// SPDX-License-Identifier: MIT
// One and two threads give the same result: the neighbour lists are built in a fixed order and
// every reduction is deterministic, so the runs agree to round-off (in practice bit for bit).
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <oneapi/tbb/global_control.h>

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
