// SPDX-License-Identifier: MIT
// The paper's dam-break cases with floating blocks (Table 1): scenes/paper_case{1..8}_3d.toml
// and the 2D sections paper_case{1..4}_2d.toml. First what every case must be at t = 0 at any
// spacing (the experiment's array with its labels, inside the reservoir, floating at its
// draft); then the 2D section of case 1, run coarse, against the band its convergence runs give.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace {

std::set<std::string> labels_of(int blocks, int dim) {
  if (dim == 2) return {"B1", "B2"};  // the section through row B
  if (blocks == 4) return {"A1", "A2", "B1", "B2"};
  return {"A1", "A2", "A3", "B1", "B2", "B3", "C1", "C2", "C3"};
}

void check_case_at_t0(int c, int dim, double l0) {
  const std::string scene = fmt::format("paper_case{}_{}d.toml", c, dim);
  CAPTURE(scene);
  CAPTURE(l0);
  auto sim = floe_test::load_scene(scene, {fmt::format("spacing={}", l0)});
  const int blocks = c <= 4 ? 4 : 9;
  const double gap = blocks == 4 ? 0.0017 : 0.0015, reservoir = 0.15, waterline = 0.15;
  const auto& pos = sim->store().column<engine::Position>();
  std::set<std::string> labels;
  struct Extent {
    engine::Vec3 lo, hi;
  };
  std::map<std::string, Extent> ext;
  for (const auto& b : sim->resources().get<engine::BodyStore>().bodies) {
    if (b.motion != engine::BodyMotion::Free) continue;
    labels.insert(b.label);
    engine::Vec3 lo = engine::Vec3::Constant(1e300), hi = -lo;
    for (engine::Index i : b.particles) {
      lo = lo.cwiseMin(pos[static_cast<std::size_t>(i)]);
      hi = hi.cwiseMax(pos[static_cast<std::size_t>(i)]);
    }
    lo.array() -= 0.5 * l0, hi.array() += 0.5 * l0;  // particles stand for their cells
    ext[b.label] = {lo, hi};
    // Inside the reservoir, across and along.
    CHECK(lo.x() >= 0.0);
    CHECK(hi.x() <= reservoir + 1e-12);
    if (dim == 3) CHECK(lo.y() >= 0.0);
    if (dim == 3) CHECK(hi.y() <= reservoir + 1e-12);
    // Floating at rest: the bottom on the fluid lattice, the draft within half a spacing of
    // Archimedes' 0.868 of the height (the bottom is rounded to the lattice).
    const double height = hi.z() - lo.z();
    CHECK(std::abs(lo.z() / l0 - std::round(lo.z() / l0)) < 1e-6);
    CHECK(std::abs((waterline - lo.z()) - 0.868 * height) <= 0.5 * l0 + 1e-12);
    // Polypropylene: 868 kg/m^3 of the block on the lattice.
    const double volume = (hi - lo).x() * (dim == 3 ? (hi - lo).y() : 1.0) * height;
    CHECK(b.mass == doctest::Approx(868.0 * volume).epsilon(1e-9));
  }
  CHECK(labels == labels_of(blocks, dim));
  // Column 1 upstream of column 2, row A at the smaller y, the experiment's gaps kept.
  CHECK(ext["B2"].lo.x() - ext["B1"].hi.x() == doctest::Approx(gap).epsilon(1e-6));
  if (dim == 3) CHECK(ext["B1"].lo.y() - ext["A1"].hi.y() == doctest::Approx(gap).epsilon(1e-6));
}

}  // namespace

TEST_CASE("PaperCases.every_case_starts_as_the_experiment_at_any_spacing") {
  for (int c = 1; c <= 4; ++c)
    for (double l0 : {0.002, 0.0025, 0.003, 0.004, 0.005, 0.006}) check_case_at_t0(c, 2, l0);
  for (int c = 1; c <= 8; ++c)
    for (double l0 : {0.005, 0.006}) check_case_at_t0(c, 3, l0);
  // 7.25 cm blocks at 4 mm and 4.8 cm blocks at 4 mm need no shrinking; 5 mm does (above).
  check_case_at_t0(1, 3, 0.004);
  check_case_at_t0(5, 3, 0.004);
}

// The 2D section of case 1 (dry bed), run coarse (l0 = 5 mm, 1900 particles, ~6 s) by the
// floe executable, as a user runs it, with the paper scene's settings (Table 4's fixed step,
// Eq. 24, Eq. 30, the PPE at 1e-8). The flow is chaotic: B1's path depends on round-off. The
// bands are the spread round-off gives this run: ten runs with the fluid density
// 1000 (1 + k 1e-12), k = 0..9 (commit of this test, 2-core VM), gave max_dx_B1 0.321-0.375 m
// (mean 0.3493, sd 0.0155) and the front at the wall at 0.4078-0.4193 s (mean 0.4141, sd
// 0.0043); each band is the mean +- 4 sd (a correct code lands outside it with probability
// ~1e-4 per observable). Checked: the pressure force on the floes scaled by 0.5 gave B1
// 0.169 m, by 1.3 0.267 m, both outside (and both inside the +-34 % band this test had before).
TEST_CASE("PaperCases.case1_2d_coarse_B1_displacement_and_front_arrival_fall_in_the_round_off_bands") {
  const std::string out = floe_test::write_temp("case1", "") + "_run";
  const auto r = floe_test::run_floe("run " + std::string(FLOE_SOURCE_DIR) +
                                     "/scenes/paper_case1_2d.toml --set spacing=0.005 --set end_time=1.5 "
                                     "--set output.snapshots=false --out " + out);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const auto obs = floe_test::summary_observables(out);
  REQUIRE(obs.count("max_dx_B1"));
  REQUIRE(obs.count("max_dx_B2"));
  REQUIRE(obs.count("front_at_wall_s"));
  const double b1 = obs.at("max_dx_B1"), front = obs.at("front_at_wall_s");
  MESSAGE(fmt::format("max_dx_B1 = {:.4f} m (band [0.287, 0.411]; paper's 3D model 0.30, experiment 0.18), "
                      "max_dx_B2 = {:.4f} m, front_at_wall_s = {:.4f} s (band [0.397, 0.431]; paper 0.41)",
                      b1, obs.at("max_dx_B2"), front));
  CHECK(b1 > 0.287);
  CHECK(b1 < 0.411);
  CHECK(front > 0.397);
  CHECK(front < 0.431);
  // The profiles: one row per 5 mm column of the 0.70 m tank. Before the front breaks on the
  // wall (t = 0.41 s) the water under the profile is all the water: its area equals the fluid's
  // (0.15 x 0.15 m less what the blocks displace) within 3 % (measured -0.8 %; splash and the
  // half-spacing surface offset account for the rest).
  for (const char* t : {"0.41", "0.83", "1.50"}) {
    const auto cols = floe_test::read_columns(out + "/profile_" + std::string(t) + ".csv", {"x", "z"});
    REQUIRE(cols.size() == 2);
    CHECK(cols[0].size() == 140);
    if (std::string(t) == "0.41") {
      double area = 0;
      for (double z : cols[1]) area += z * 0.005;
      const double fluid_area = 810 * 0.005 * 0.005;  // 810 fluid particles at t = 0
      CHECK(std::abs(area / fluid_area - 1) < 0.03);
    }
  }
}
