// SPDX-License-Identifier: MIT
// The plotting tools run on a real run directory and write what they say they write.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {
/// Runs tools/ARGS with the system Python; returns its output, checks it exits 0.
std::string run_tool(const std::string& args) {
  const std::string cmd = "/usr/bin/python3 " + std::string(FLOE_SOURCE_DIR) + "/tools/" + args + " 2>&1";
  std::string text;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, p)) text += buf;
    CHECK(pclose(p) == 0);
  }
  return text;
}
}  // namespace

TEST_CASE("Tools.plot_bodies_writes_the_png_and_the_displacement_table") {
  const std::string out = floe_test::write_temp("plot", "") + "_run";
  const auto r = floe_test::run_floe("run " + std::string(FLOE_SOURCE_DIR) + "/scenes/dem_head_on_3d.toml --out " + out);
  REQUIRE(r.exit_code == 0);
  const std::string text = run_tool("plot_bodies.py " + out + " 0.05");
  CAPTURE(text);
  CHECK(std::ifstream(out + "/bodies.png").good());
  // A starts at x = 0.1025 m moving +x at 0.5 m/s; it bounces back after 5 ms.
  CHECK(text.find("       A    0.1025") != std::string::npos);
  CHECK(text.find("       B    0.1875") != std::string::npos);
}

TEST_CASE("Tools.paper_report_writes_the_plots_and_the_table_against_the_paper") {
  const std::string out = floe_test::write_temp("paper_report", "") + "_run";
  const auto r = floe_test::run_floe("run " + std::string(FLOE_SOURCE_DIR) +
                                     "/scenes/paper_case1_2d.toml --set spacing=0.006 --set end_time=0.5 --set output.snapshot_every=0.25 --out " + out);
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string text = run_tool("paper_report.py " + out + " --frames 2");
  CAPTURE(text);
  for (const char* f : {"/report_trajectories.png", "/report_profiles.png", "/report_frames.png", "/report.md"})
    CHECK(std::ifstream(out + f).good());
  // B1 against the paper's numbers for case 1 (experiment 0.18 m, model 0.30 m), the front against 0.41 s.
  CHECK(text.find("| max_dx_B1 |") != std::string::npos);
  CHECK(text.find("| 0.18 | 0.3 (t ~ 1.5 s) |") != std::string::npos);
  CHECK(text.find("|  | 0.41 |") != std::string::npos);
}

TEST_CASE("Tools.study_runs_a_ladder_and_reports_rates_means_and_orders") {
  // Two coarse rungs of the Stoker study (the bore's speed as a least-squares rate, the depth
  // behind it as a windowed mean): the tool must run both, write its three files, and find both
  // errors within the 10 % the physics test asserts at 5 mm (measured 4.0 % and 7.7 % at 10 mm).
  const std::string study = floe_test::write_temp("mini_study.toml", R"(
name = "mini_stoker"
target_error = 0.1
scene = "scenes/dambreak_instant_wet50_2d.toml"
set = ["output.every=0.0025"]
[[knob]]
name = "spacing"
key = "spacing"
values = [0.01, 0.0075]
[[reference]]
observable = "front_x_m"
value = 1.13642
slope_from = 0.15
slope_to = 0.35
[[reference]]
observable = "level_dam10_m"
value = 0.0924288
average_from = 0.15
average_to = 0.25
)");
  const std::string out = study + "_out";
  const std::string text = run_tool("study.py " + study + " --out " + out + " --floe " + std::string(FLOE_EXE));
  CAPTURE(text);
  for (const char* f : {"/study.csv", "/study.png", "/study.md"}) CHECK(std::ifstream(out + f).good());
  std::ifstream csv(out + "/study.csv");
  std::string line;
  int rows = 0;
  std::getline(csv, line);  // header: knob,value,observable,floe,reference,error,wall_s,...
  // The cheapest run within the target is the one of least wall time among those within it:
  // which rung that is depends on the machine's load, so the test finds it in the csv.
  double cheapest_wall = 1e300;
  std::string cheapest_value;
  while (std::getline(csv, line)) {
    ++rows;
    CAPTURE(line);
    CHECK(line.find(",done") != std::string::npos);
    std::vector<std::string> field;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      field.push_back(line.substr(a, b - a));
    }
    REQUIRE(field.size() >= 7);
    if (std::stod(field[5]) <= 0.1 && std::stod(field[6]) < cheapest_wall)
      cheapest_wall = std::stod(field[6]), cheapest_value = fmt::format("{:g}", std::stod(field[1]));
  }
  CHECK(rows == 4);  // 2 rungs x 2 observables
  REQUIRE(!cheapest_value.empty());
  std::ifstream md(out + "/study.md");
  const std::string summary((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CAPTURE(summary);
  CHECK(summary.find("observed order between neighbouring rungs") != std::string::npos);
  CHECK(summary.find("cheapest run within 0.1: spacing = " + cheapest_value + " ") != std::string::npos);
}

// floe describe: what the registry and a scene know of one system, read from its constructor
// (parameters with their bounds and defaults) and its declare() (reads, writes).
TEST_CASE("Tools.describe_lists_a_systems_parameters_reads_and_writes") {
  auto r = floe_test::run_floe("describe mps/collision");
  CAPTURE(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("mps/collision  [phase collide]") != std::string::npos);
  CHECK(r.output.find("restitution            number in [0, 1]           0.2") != std::string::npos);
  CHECK(r.output.find("writes: position, velocity, collision_velocity_change") != std::string::npos);
  r = floe_test::run_floe("describe dem/contact_force");  // not in the reference scene's pipeline alone
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("tangential") != std::string::npos);
  r = floe_test::run_floe("describe mps/colision");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no system 'mps/colision'; registered: ") != std::string::npos);
  r = floe_test::run_floe("describe observe/drift");  // an observer needs an [[observable]] table
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("give --scene with one") != std::string::npos);
}
