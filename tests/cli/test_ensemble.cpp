// SPDX-License-Identifier: MIT
// `floe ensemble`: reproducible members (same seed, same ensemble.csv), each member exactly the
// plain run of its perturbed scene, the draws inside their bounds and spread as declared, and bad
// [ensemble] tables refused with exit 2 before any member runs.
#include "engine/ensemble/ensemble_spec.hpp"
#include "engine/ensemble/random.hpp"
#include "engine/ensemble/statistics.hpp"
#include "engine/store/body_store.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using floe_test::fresh_dir;
using floe_test::read_file;
using floe_test::run_floe;
using floe_test::write_temp;

namespace {

// Paper case 1 in 2D at 5 mm to 0.05 s: two blocks B1, B2 (14 particles long, gap 1.7 mm) on the
// reservoir behind the rising gate. A member takes about a second.
const std::string kScene = R"(dimension = 2
spacing = 0.005
end_time = 0.05
gravity = [0, -9.81]
[domain]
min = [-0.05, -0.05]
max = [0.75, 0.40]
[time]
courant = 0.2
max_velocity = 2.43
[[tank]]
label = "tank"
min = [0, 0]
max = [0.7, 0.3]
material = "plexiglass"
[[solid_box]]
label = "gate"
min = [0.15, 0]
max = [0.155, 0.3]
velocity = [0, 0.4]
motion_start = 0.0
motion_end = 0.2
material = "plexiglass"
[[fluid_block]]
min = [0, 0]
max = [0.15, 0.15]
[[floe_array]]
rows = 1
first_row = "B"
columns = 2
size = [0.0725, 0.0195]
density = 868.0
material = "polypropylene"
gap = 0.0017
fit_x = [0.0, 0.15]
waterline = 0.15
centre = [0.075]
offsets = [[0.0], [0.0]]
[material.plexiglass]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.412
damping_ratio = 0.05
[material.polypropylene]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
damping_ratio = 0.05
[output]
every = 0.01
snapshots = false
[[observable]]
type = "max_displacement"
name = "max_dx"
[[observable]]
type = "volume_error"
name = "volume_error"
[ensemble]
members = 3
seed = 7
)";

// Each block +-0.8 mm along the tank (2 x 0.8 = 1.6 mm < the 1.7 mm gap: they never touch), the
// gate's speed scaled by +-5 %, the blocks' friction 0.412 +- 0.05 cut at [0.3, 0.52].
const std::string kVary = R"(
[[ensemble.vary]]
key = "floe_array.0.offsets"
width = 0.0008
[[ensemble.vary]]
key = "solid_box.0.velocity"
mode = "scale"
width = 0.05
draws = "one"
[[ensemble.vary]]
key = "material.polypropylene.friction"
distribution = "normal"
width = 0.05
bounds = [0.3, 0.52]
)";

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

// The spec as `floe ensemble` reads it (its keys resolved to their base values).
engine::EnsembleSpec spec_of(const std::string& text) {
  engine::LoadOptions load;
  load.ensemble = true;
  auto sim = engine::Simulation::from_string(text, "ensemble_spec.toml", {}, floe_test::registry(), load);
  return sim->scene().ensemble;
}

}  // namespace

TEST_CASE("Ensemble.the_same_seed_gives_the_same_ensemble_csv_and_a_member_is_the_plain_run_of_its_scene") {
  const std::string scene = write_temp("ensemble_case1_2d.toml", kScene + kVary);
  const std::string a = fresh_dir("ensemble_a"), b = fresh_dir("ensemble_b"), plain = fresh_dir("ensemble_plain");
  const auto ra = run_floe("ensemble " + scene + " --out " + a + " --quiet");
  REQUIRE_MESSAGE(ra.exit_code == 0, ra.output);
  const auto rb = run_floe("ensemble " + scene + " --out " + b + " --quiet --jobs 2");
  REQUIRE_MESSAGE(rb.exit_code == 0, rb.output);
  const std::string csv = read_file(a + "/ensemble.csv");
  CHECK(csv == read_file(b + "/ensemble.csv"));  // one member at a time or two: the same digits

  const auto rows = lines(csv);
  REQUIRE(rows.size() == 4);  // header + 3 members
  const auto header = split(rows[0]);
  CHECK(header[0] == "member");
  CHECK(header[2] == "floe_array.0.offsets[0][0]");
  CHECK(std::find(header.begin(), header.end(), "max_dx_B1") != header.end());
  for (std::size_t m = 1; m < rows.size(); ++m) CHECK(split(rows[m])[1] == "done");
  // Each member's fluid count beside its numbers (a shifted block can take or leave a column of
  // the fluid lattice): member 1's is the count its own summary.json reports.
  const auto fluid_column = std::find(header.begin(), header.end(), "particles_fluid");
  REQUIRE(fluid_column != header.end());
  const std::string member_summary = read_file(a + "/member_001/summary.json");
  const auto at = member_summary.find("\"fluid\": ");
  REQUIRE(at != std::string::npos);
  CHECK(split(rows[1])[static_cast<std::size_t>(fluid_column - header.begin())] ==
        member_summary.substr(at + 9, member_summary.find_first_of(",}", at) - at - 9));
  // The three members differ (their blocks start in different places).
  CHECK(split(rows[1])[2] != split(rows[2])[2]);

  // Member 1 again as a plain run, with the --set list its member.json records.
  const std::string plan = read_file(a + "/member_001/member.json");
  std::string sets;
  for (const auto& l : lines(plan))  // "set": [ one "KEY=VALUE" a line ]
    if (l.rfind("    \"", 0) == 0) sets += " --set '" + l.substr(5, l.rfind('"') - 5) + "'";
  CHECK(sets.find("solid_box.0.velocity=") != std::string::npos);
  const auto rp = run_floe("run " + scene + " --out " + plain + " --quiet --threads 2" + sets);
  REQUIRE_MESSAGE(rp.exit_code == 0, rp.output);
  for (const char* file : {"observables.csv", "bodies.csv"})  // diagnostics.csv holds timings
    CHECK_MESSAGE(read_file(plain + "/" + file) == read_file(a + "/member_001/" + file), file);

  // ensemble.json: the statistics of what ensemble.csv holds.
  const std::string json = read_file(a + "/ensemble.json");
  CHECK(json.find("\"max_dx_B1\": {\"n\": 3") != std::string::npos);

  // The report: a band plot and the table of ensemble.json.
  const std::string report = floe_test::shell(std::string("/usr/bin/python3 ") + FLOE_SOURCE_DIR + "/tools/ensemble_report.py " + a);
  CHECK_MESSAGE(fs::exists(a + "/report_bands.png"), report);
  CHECK(read_file(a + "/report.md").find("| max_dx_B1 | 3 |") != std::string::npos);

  // The same command again keeps the finished members and writes the same table.
  const auto again = run_floe("ensemble " + scene + " --out " + a);
  REQUIRE_MESSAGE(again.exit_code == 0, again.output);
  CHECK(again.output.find("member   2 kept from an earlier run") != std::string::npos);
  CHECK(read_file(a + "/ensemble.csv") == csv);
}

TEST_CASE("Ensemble.draws_stay_in_their_bounds_and_have_the_declared_spread") {
  const auto spec = spec_of(kScene + kVary);
  REQUIRE(spec.vary.size() == 3);
  const long n = 4000;
  std::vector<double> offset, friction;
  for (long m = 0; m < n; ++m) {
    const auto d = engine::draw_member(spec, 7, m);
    offset.push_back(d.values[0].rows[1][0]);
    friction.push_back(d.values[2].rows[0][0]);
    // One draw for the gate's vector: its x stays 0 (0 scaled), z within 0.4 (1 +- 0.05).
    CHECK(d.values[1].rows[0][0] == 0.0);
    CHECK(std::abs(d.values[1].rows[1][0] - 0.4) <= 0.4 * 0.05);
    CHECK(std::abs(d.values[0].rows[0][0]) <= 0.0008);
    CHECK(d.values[2].rows[0][0] >= 0.3);
    CHECK(d.values[2].rows[0][0] <= 0.52);
  }
  // Uniform on [-w, w]: mean 0, sd w / sqrt(3); 4000 draws give the mean to about
  // 3 sd / sqrt(n) = 2.2e-5 m and the sd to about 2 %.
  const auto so = engine::summarise(offset);
  CHECK(std::abs(so.mean) < 3.0 * 0.0008 / std::sqrt(3.0) / std::sqrt(static_cast<double>(n)));
  CHECK(so.sd == doctest::Approx(0.0008 / std::sqrt(3.0)).epsilon(0.03));
  CHECK(so.q10 == doctest::Approx(-0.8 * 0.0008).epsilon(0.05));
  // Normal(0.412, 0.05) cut at [0.3, 0.52] (a = -2.24, b = +2.16 sd): the truncated normal's
  // mean mu + sigma (phi(a) - phi(b)) / Z = 0.4117 and sd sigma sqrt(1 + (a phi(a) - b phi(b)) / Z
  // - ((phi(a) - phi(b)) / Z)^2) = 0.0458 (Z = 0.972); 4000 draws give the mean to 0.0007 (1 sd)
  // and the sd to about 1 %.
  const auto sf = engine::summarise(friction);
  CHECK(sf.mean == doctest::Approx(0.4117).epsilon(0.005));
  CHECK(sf.sd == doctest::Approx(0.0458).epsilon(0.05));
  // Member m is the same whatever else is drawn: its own stream.
  CHECK(engine::draw_member(spec, 7, 5).varied_numbers(spec) == engine::draw_member(spec, 7, 5).varied_numbers(spec));
  CHECK(engine::draw_member(spec, 7, 5).varied_numbers(spec) != engine::draw_member(spec, 8, 5).varied_numbers(spec));
}

TEST_CASE("Ensemble.splitmix64_gives_its_published_first_outputs") {
  // The first outputs of SplitMix64 seeded with 1234567, as Rosetta Code's "Pseudo-random
  // numbers/Splitmix64" lists them: a change to the generator would change every member.
  engine::SplitMix64 g(1234567);
  CHECK(g.next() == 6457827717110365317ull);
  CHECK(g.next() == 3203168211198807973ull);
  CHECK(g.next() == 9817491932198370423ull);
}

TEST_CASE("Ensemble.quantiles_follow_the_linear_rule_of_numpy_and_r") {
  const auto s = engine::summarise({4.0, 1.0, 3.0, 2.0, std::nan("")});
  CHECK(s.n == 4);
  CHECK(s.mean == 2.5);
  CHECK(s.min == 1.0);
  CHECK(s.max == 4.0);
  CHECK(s.q50 == 2.5);
  CHECK(s.q10 == doctest::Approx(1.3));  // 1 + 0.1 * 3 * (2 - 1)
  CHECK(s.q90 == doctest::Approx(3.7));
  CHECK(s.sd == doctest::Approx(std::sqrt(5.0 / 3.0)));
}

TEST_CASE("Ensemble.bad_ensemble_tables_are_refused_before_any_member_runs") {
  struct Case {
    const char* name;
    std::string vary;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"unknown key", "[[ensemble.vary]]\nkey = \"floe_array.0.ofsets\"\nwidth = 0.001\n", "'floe_array.0.ofsets' is not in the scene"},
      {"negative width", "[[ensemble.vary]]\nkey = \"floe_array.0.offsets\"\nwidth = -0.001\n", "width"},
      {"a normal without bounds", "[[ensemble.vary]]\nkey = \"material.polypropylene.friction\"\ndistribution = \"normal\"\nwidth = 0.05\n",
       "give bounds"},
      {"an integer key", "[[ensemble.vary]]\nkey = \"floe_array.0.columns\"\nwidth = 1.0\n", "is an integer"},
      {"a typo in the table", "[[ensemble.vary]]\nkey = \"floe_array.0.offsets\"\nwidth = 0.0008\ndistrbution = \"normal\"\n",
       "distrbution"},
      // +-1 mm each: two neighbours moving towards each other close the 1.7 mm gap.
      {"bounds that put a floe into another", "[[ensemble.vary]]\nkey = \"floe_array.0.offsets\"\nwidth = 0.001\n",
       "rows 0 and 1 at opposite ends"},
      // The array's centre +-1 cm: the upstream block leaves the tank at the lower end.
      {"bounds that put a floe outside the tank", "[[ensemble.vary]]\nkey = \"floe_array.0.centre\"\nwidth = 0.01\n",
       "reaches outside the interior of tank"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.name);
    const std::string scene = write_temp("ensemble_bad.toml", kScene + c.vary);
    const std::string out = fresh_dir("ensemble_bad");
    const auto r = run_floe("ensemble " + scene + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK_MESSAGE(r.output.find(c.expect) != std::string::npos, r.output);
    CHECK_MESSAGE(r.output.find(scene) != std::string::npos, r.output);  // names the file
    CHECK(!fs::exists(out + "/member_000"));                              // nothing ran
  }
  // No [[ensemble.vary]] at all, or no member count.
  const std::string none = write_temp("ensemble_none.toml", kScene);
  auto r = run_floe("ensemble " + none + " --out " + fresh_dir("ensemble_none"));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no [[ensemble.vary]]") != std::string::npos);
  // --only names a key the scene does not vary; --dry-run proves the bounds and runs nothing.
  const std::string good = write_temp("ensemble_good.toml", kScene + kVary);
  const std::string dry = fresh_dir("ensemble_dry");
  r = run_floe("ensemble " + good + " --out " + dry + " --only gravity");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--only gravity: " + good + " varies no such key; accepted: floe_array.0.offsets, solid_box.0.velocity, "
                      "material.polypropylene.friction") != std::string::npos);
  r = run_floe("ensemble " + good + " --out " + dry + " --dry-run --only material.polypropylene.friction");
  CHECK_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("member   2: --set 'material.polypropylene.friction=") != std::string::npos);
  CHECK(r.output.find("offsets") == std::string::npos);  // the others stay at their base
  CHECK(!fs::exists(dry + "/member_000"));
  // A plain run of a scene with an [ensemble] table ignores it, even one whose varied key the
  // scene no longer gives (a gate given a history instead of `velocity`).
  r = run_floe("check " + write_temp("ensemble_plain.toml", kScene + kVary));
  CHECK_MESSAGE(r.exit_code == 0, r.output);
  r = run_floe("check " + write_temp("ensemble_plain_absent.toml", kScene + cases[0].vary));
  CHECK_MESSAGE(r.exit_code == 0, r.output);
}

TEST_CASE("FloeArray.offsets_move_each_floe_and_a_shift_into_a_neighbour_or_the_gate_is_refused") {
  auto com_x = [](engine::Simulation& sim, const std::string& label) {
    for (const auto& b : sim.resources().get<engine::BodyStore>().bodies)
      if (b.label == label) return b.com.x();
    FAIL("no body " << label);
    return 0.0;
  };
  auto even = floe_test::load_text(kScene);
  auto shifted = floe_test::load_text(kScene, {"floe_array.0.offsets=[[-0.0005], [0.0007]]"});
  CHECK(com_x(*shifted, "B1") - com_x(*even, "B1") == doctest::Approx(-0.0005).epsilon(1e-12));
  CHECK(com_x(*shifted, "B2") - com_x(*even, "B2") == doctest::Approx(0.0007).epsilon(1e-12));
  auto refused = [](const std::vector<std::string>& set, const std::string& expect) {
    try {
      floe_test::load_text(kScene, set);
      FAIL("accepted " << set.front());
    } catch (const engine::SceneError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(expect) != std::string::npos, e.what());
    }
  };
  refused({"floe_array.0.offsets=[[0.0]]"}, "offsets: has 1 rows; the array has 1 x 2 = 2 floes, one row each");
  refused({"floe_array.0.offsets=[[0.001], [-0.001]]"}, "floes 'B1' and 'B2' overlap at the start");
  refused({"floe_array.0.offsets=[[0.0], [0.006]]"}, "floe 'B2' overlaps solid box 'gate' at the start");
}

TEST_CASE("Ensemble.a_stopped_ensemble_loses_no_member_and_goes_on_where_it_stopped") {
  // Members of 0.6 s (several seconds each): the ensemble is stopped by SIGTERM while member 1
  // runs. It passes the stop on, writes ensemble.csv with what it has and exits 130; the same
  // command again keeps member 0, resumes member 1 from its checkpoint and runs member 2, and
  // the table is the one an ensemble never stopped gives.
  const std::string scene = write_temp("ensemble_stop.toml", kScene + kVary);
  const std::string dir = fresh_dir("ensemble_stop"), whole = fresh_dir("ensemble_whole");
  const std::string args = scene + " --set end_time=0.6 --quiet --jobs 1";
  const std::string pid_file = dir + ".pid";
  floe_test::shell(std::string(FLOE_EXE) + " ensemble " + args + " --out " + dir + " > /dev/null 2>&1 & echo $! > " + pid_file);
  std::string pid = floe_test::read_file(pid_file);
  pid = pid.substr(0, pid.find('\n'));
  // Wait for member 1's first checkpoint (the scene's default: every end_time / 10), then stop.
  for (int i = 0; i < 3000 && !fs::exists(dir + "/member_001/checkpoint.h5"); ++i) floe_test::shell("sleep 0.1");
  REQUIRE(fs::exists(dir + "/member_001/checkpoint.h5"));
  floe_test::shell("kill -TERM " + pid + "; while kill -0 " + pid + " 2>/dev/null; do sleep 0.1; done");
  const auto rows = lines(read_file(dir + "/ensemble.csv"));
  REQUIRE(rows.size() == 4);
  CHECK(split(rows[1])[1] == "done");
  CHECK(split(rows[2])[1] == "interrupted");
  CHECK(split(rows[3])[1] == "not run");

  const auto again = run_floe("ensemble " + args + " --out " + dir);
  REQUIRE_MESSAGE(again.exit_code == 0, again.output);
  const auto fresh = run_floe("ensemble " + args + " --out " + whole);
  REQUIRE_MESSAGE(fresh.exit_code == 0, fresh.output);
  CHECK(read_file(dir + "/ensemble.csv") == read_file(whole + "/ensemble.csv"));
  CHECK(read_file(dir + "/member_001/bodies.csv") == read_file(whole + "/member_001/bodies.csv"));
  CHECK(read_file(dir + "/member_001/summary.json").find("\"resumed_from_step\"") != std::string::npos);
}
