// SPDX-License-Identifier: MIT
// Observers read straight off a still water column: a gauge over the water reads its level, a
// gauge over the dry bed reads the bed, and a front that is not there reads "none" (0). The
// same column is placed once above and once entirely below z = 0 / x = 0, where the maximum
// of all-negative coordinates must not come out as 0 (the reduction once started at 0.0: a dry
// gauge read l0/2 instead of bed_z, and a tank below z = 0 read the level 0.5 l0).
#include "engine/store/core_components.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

namespace {
/// A 2D tank [x0, x0 + 0.2] x [z0, z0 + 0.2] with a still column 0.1 m wide and 0.1 m deep at
/// its left end; gauges over the water (x0 + 0.05) and over the dry bed (x0 + 0.15).
std::map<std::string, double> observe_column(double x0, double z0) {
  auto sim = floe_test::load_text(fmt::format(R"(
dimension = 2
spacing = 0.01
end_time = 0.002
[domain]
min = [{0}, {1}]
max = [{2}, {3}]
[time]
max_velocity = 1.0
[[tank]]
min = [{4}, {5}]
max = [{6}, {7}]
[[fluid_block]]
min = [{4}, {5}]
max = [{8}, {9}]
[[observable]]
type = "water_level"
name = "wet_m"
x = {10}
bed_z = {5}
[[observable]]
type = "water_level"
name = "dry_m"
x = {11}
bed_z = {5}
[[observable]]
type = "surge_front"
name = "front_m"
origin_x = {4}
bed_z = {5}
[[observable]]
type = "surge_front"
name = "bore_m"
origin_x = {4}
bed_z = {5}
still_depth = 0.15
)",
                                              x0 - 0.05, z0 - 0.05, x0 + 0.25, z0 + 0.25, x0, z0, x0 + 0.2, z0 + 0.2, x0 + 0.1,
                                              z0 + 0.1, x0 + 0.05, x0 + 0.15));
  sim->step();
  sim->observe();
  std::map<std::string, double> m;
  for (const auto& [n, v] : sim->resources().get<engine::Observables>().values) m[n] = v;
  return m;
}
}  // namespace

TEST_CASE("Observers.water_level_and_surge_front_read_a_still_column_anywhere_in_space") {
  const double l0 = 0.01;
  for (auto [x0, z0] : {std::pair{0.0, 0.0}, std::pair{-0.6, -0.5}}) {
    CAPTURE(x0);
    CAPTURE(z0);
    const auto m = observe_column(x0, z0);
    MESSAGE(fmt::format("wet {:.4f} dry {:.4f} front {:.4f} bore {:.4f} (bed z {})", m.at("wet_m"), m.at("dry_m"), m.at("front_m"),
                        m.at("bore_m"), z0));
    // The column's top particle centre is 0.095 m above the bed; + l0/2 is its surface 0.1 m.
    CHECK(std::abs(m.at("wet_m") - (z0 + 0.1)) < 0.1 * l0);
    CHECK(m.at("dry_m") == z0);                              // no water at the gauge: the bed
    CHECK(std::abs(m.at("front_m") - 0.1) < 0.1 * l0);       // the column's own edge, from the back wall
    CHECK(m.at("bore_m") == 0.0);                            // no water above 0.15 m + l0: no bore front
  }
}
