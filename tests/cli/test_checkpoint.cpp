// SPDX-License-Identifier: MIT
// Checkpoint and resume: a run stopped half-way (at its end_time, by Ctrl-C, or by kill -9) and
// continued with `floe resume` gives the same digits as the run that was never stopped —
// observables.csv, bodies.csv and the snapshots compared byte for byte — with no row lost or
// written twice; a checkpoint of another version or a damaged one is refused with exit 2.
#include "engine/io/checkpoint.hpp"
#include "tests/support/scene_runner.hpp"
#include "tests/support/snapshot_bytes.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using floe_test::run_floe;
using floe_test::fresh_dir;
using floe_test::shell;
using floe_test::write_temp;

namespace {
std::string read(const fs::path& p) { return floe_test::read_file(p.string()); }
}  // namespace

namespace {

// 2D dam break, 1 cm, with a snapshot series: about a second to 0.2 s.
const std::string kFluidScene = R"(dimension = 2
spacing = 0.01
end_time = 0.2
[domain]
min = [-0.05, -0.05]
max = [0.45, 0.25]
[time]
max_velocity = 1.5
[[tank]]
min = [0.0, 0.0]
max = [0.4, 0.2]
[[fluid_block]]
min = [0.0, 0.0]
max = [0.1, 0.15]
[output]
every = 0.01
snapshot_every = 0.05
[[observable]]
type = "volume_error"
name = "volume_error"
[[observable]]
type = "surge_front"
name = "front_m"
)";

// Two heavy floes dropped onto each other and the bed, then hit by the dam-break wave: contacts
// begin, last and end, so the DEM contact history and the coupling's state cross the checkpoint.
const std::string kFloeScene = R"(dimension = 2
spacing = 0.01
end_time = 0.3
gravity = [0.0, -9.81]
[domain]
min = [-0.05, -0.05]
max = [0.45, 0.25]
[time]
max_velocity = 1.5
[[tank]]
label = "tank"
min = [0.0, 0.0]
max = [0.4, 0.2]
material = "wall"
[[fluid_block]]
min = [0.0, 0.0]
max = [0.1, 0.15]
[[floe]]
label = "low"
size = [0.06, 0.03]
centre = [0.25, 0.035]
density = 2500.0
material = "ice"
[[floe]]
label = "high"
size = [0.06, 0.03]
centre = [0.255, 0.075]
density = 2500.0
material = "ice"
[material.wall]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.4
damping_ratio = 0.05
[material.ice]
youngs_modulus = 1.0e9
poisson_ratio = 0.33
friction = 0.4
damping_ratio = 0.05
[output]
every = 0.01
snapshot_every = 0.05
[[observable]]
type = "volume_error"
name = "volume_error"
[[observable]]
type = "max_displacement"
name = "moved_m"
axis = "x"
# Every observer with a running state, so that the resume test covers its save/load.
[[observable]]
type = "drift"
name = "drift_m"
[[observable]]
type = "energy_gain"
name = "gain_J"
[[observable]]
type = "fluid_energy"
name = "fluid_J"
[[observable]]
type = "front_arrival"
name = "front_s"
[[observable]]
type = "slide_accel"
name = "accel_mps2"
body = "high"
direction = [1.0, 0.0]
t_begin = 0.05
t_end = 0.25
[[observable]]
type = "surface_profile"
name = "profile"
times = [0.05, 0.25]
[[observable]]
type = "contact_time"
name = "contact_s"
body = "high"
[[observable]]
type = "rebound_ratio"
name = "rebound"
body = "high"
[[observable]]
type = "draft"
name = "draft_m"
body = "low"
gauge_x = 0.35
[[observable]]
type = "probe_pressure"
name = "p_bed_Pa"
at = [0.05, 0.0]
[[observable]]
type = "water_level"
name = "level_m"
x = 0.15
[[observable]]
type = "surge_front"
name = "front_m"
)";




/// The datasets of DIR/snapshots.h5, group by group.
std::vector<std::string> snapshot_bytes(const std::string& dir) {
  auto groups = floe_test::snapshot_datasets(dir + "/snapshots.h5");
  REQUIRE(fs::exists(dir + "/snapshots.h5"));
  return groups;
}

/// Every line of a CSV has the header's number of fields (no ragged line left by a kill).
bool csv_whole(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  long fields = -1;
  while (std::getline(f, line)) {
    const long n = std::count(line.begin(), line.end(), ',');
    if (fields < 0) fields = n;
    if (n != fields) return false;
  }
  const std::string all = read(path);
  return fields >= 0 && !all.empty() && all.back() == '\n';
}

/// The run to the end and the stopped-then-resumed run wrote the same digits.
void check_same_run(const std::string& full, const std::string& resumed, bool bodies) {
  CHECK(read(fs::path(full) / "observables.csv") == read(fs::path(resumed) / "observables.csv"));
  if (bodies) CHECK(read(fs::path(full) / "bodies.csv") == read(fs::path(resumed) / "bodies.csv"));
  for (const auto& e : fs::directory_iterator(full))  // the observers' tables (profile_<t>.csv)
    if (e.path().filename().string().rfind("profile_", 0) == 0) {
      CAPTURE(e.path().filename().string());
      CHECK(read(e.path()) == read(fs::path(resumed) / e.path().filename()));
    }
  const auto a = snapshot_bytes(full), b = snapshot_bytes(resumed);
  CHECK(a.size() == b.size());
  REQUIRE(!a.empty());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    CAPTURE(i);
    CHECK(a[i] == b[i]);
  }
  CHECK(read(fs::path(full) / "snapshots.xmf") == read(fs::path(resumed) / "snapshots.xmf"));
  // The rows of the per-step diagnostics: the same steps, each once (timings differ).
  auto steps = [](const std::string& dir) {
    return floe_test::read_columns(dir + "/diagnostics.csv", {"step", "t", "dt", "ppe_iterations"});
  };
  CHECK(steps(full) == steps(resumed));
  CHECK(csv_whole(resumed + "/observables.csv"));
  CHECK(csv_whole(resumed + "/diagnostics.csv"));
}

}  // namespace

TEST_CASE("Checkpoint.a_fluid_run_stopped_at_half_time_and_resumed_gives_the_same_digits") {
  const std::string scene = write_temp("ck_fluid.toml", kFluidScene);
  const std::string full = fresh_dir("ck_fluid_full"), part = fresh_dir("ck_fluid_part");
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --out " + full).exit_code == 0);
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --set end_time=0.1 --out " + part).exit_code == 0);
  CHECK(fs::exists(fs::path(part) / "checkpoint.h5"));
  CHECK(fs::exists(fs::path(part) / "checkpoint.prev.h5"));  // the last two are kept
  // The scene file may change or go: the checkpoint holds the scene.
  fs::remove(scene);
  const auto r = run_floe("resume " + part + " --end-time 0.2 --quiet --threads 2");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const auto summary = read(fs::path(part) / "summary.json");
  CHECK(summary.find("\"status\": \"done\"") != std::string::npos);
  CHECK(summary.find("\"resumed_from_step\": ") != std::string::npos);
  check_same_run(full, part, false);
}

TEST_CASE("Checkpoint.a_gate_history_read_from_a_csv_resumes_with_the_numbers_it_was_read_with") {
  // The dam break held by a gate that rises along a CSV position history. After the checkpoint
  // the file is rewritten with other numbers: the resumed run must still follow the numbers the
  // run started with (the checkpoint keeps them) and give the uninterrupted run's digits.
  const std::string gate = "[[solid_box]]\nlabel = \"gate\"\nmin = [0.1, 0.0]\nmax = [0.12, 0.2]\n"
                           "position_history = \"ck_gate.csv\"\n";
  const std::string scene = write_temp("ck_gate.toml", kFluidScene + gate);
  write_temp("ck_gate.csv", "t, dx, dz\n0, 0, 0\n0.02, 0, 0.002\n0.08, 0, 0.03\n0.2, 0, 0.04\n");
  const std::string full = fresh_dir("ck_gate_full"), part = fresh_dir("ck_gate_part");
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --out " + full).exit_code == 0);
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --set end_time=0.1 --out " + part).exit_code == 0);
  write_temp("ck_gate.csv", "t, dx, dz\n0, 0, 0\n0.2, 0, 0.001\n");
  fs::remove(scene);
  const auto r = run_floe("resume " + part + " --end-time 0.2 --quiet --threads 2");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  check_same_run(full, part, false);
}

TEST_CASE("Checkpoint.a_floe_in_waves_resumed_past_the_scenes_end_gives_the_same_digits") {
  // A paddle, a damping zone and a floating floe, with every wave observer (their records are
  // running state; no dead band on the gauges: at l0 = 2 cm the 5 cm wave is 2.5 particles high
  // and its ramp's first waves are within the default l0 / 2 of the mean): stopped at 1.2 s and
  // resumed to 2.5 s, it must give the digits of the
  // run straight to 2.5 s. The part run's scene ends at 1.2 s, so this also checks that the paddle's
  // motion does not end with the scene's end_time (its last period repeats).
  const std::string flume = R"(dimension = 2
spacing = 0.02
end_time = 2.5
[domain]
min = [-0.05, -0.05]
max = [2.45, 0.55]
[time]
max_velocity = 2.0
[system."mps/correction"]
settle_time = 0.3
[[tank]]
min = [0.0, 0.0]
max = [2.4, 0.45]
material = "wall"
[[fluid_block]]
min = [0.1, 0.0]
max = [2.4, 0.3]
[[wavemaker]]
x = 0.1
height = 0.05
period = 0.8
ramp_periods = 1
start_time = 0.3
material = "wall"
[[damping_zone]]
x_start = 1.6
x_end = 2.4
[[floe]]
label = "F"
size = [0.1, 0.06]
centre = [1.0]
waterline = 0.3
density = 900.0
material = "ice"
[material.wall]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.4
[material.ice]
youngs_modulus = 3.3e9
poisson_ratio = 0.4
friction = 0.4
[output]
every = 0.01
snapshot_every = 0.5
[[observable]]
type = "wave_height"
name = "H"
x = 0.6
t_start = 0.5
t_end = 2.5
dead_band = 0.0
[[observable]]
type = "wave_period"
name = "T"
x = 0.6
t_start = 0.5
t_end = 2.5
dead_band = 0.0
[[observable]]
type = "reflection"
name = "Kr"
x1 = 0.4
x2 = 0.6
t_start = 0.5
t_end = 2.5
[[observable]]
type = "floe_motion"
name = "surge"
quantity = "surge_amplitude"
t_start = 0.5
t_end = 2.5
[[observable]]
type = "floe_motion"
name = "drift"
quantity = "drift_velocity"
t_start = 0.5
t_end = 2.5
)";
  const std::string scene = write_temp("ck_waves.toml", flume);
  const std::string full = fresh_dir("ck_waves_full"), part = fresh_dir("ck_waves_part");
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --out " + full).exit_code == 0);
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --set end_time=1.2 --out " + part).exit_code == 0);
  const auto r = run_floe("resume " + part + " --end-time 2.5 --quiet --threads 2");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  check_same_run(full, part, true);
  // The observers measured something: waves reached the gauges and moved the floe.
  const auto obs = floe_test::summary_observables(full);
  CHECK(obs.at("H") > 0.01);
  CHECK(obs.at("surge") > 0.005);
}

TEST_CASE("Checkpoint.floes_in_contact_interrupted_with_ctrl_c_and_resumed_give_the_same_digits") {
  const std::string scene = write_temp("ck_floes.toml", kFloeScene);
  const std::string full = fresh_dir("ck_floes_full"), part = fresh_dir("ck_floes_part");
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --out " + full).exit_code == 0);
  // The floes touch (DEM pairs in contact) before and after the interruption.
  const auto pairs = floe_test::read_columns(full + "/diagnostics.csv", {"t", "dem_pairs"});
  REQUIRE(pairs.size() == 2);
  int touching_early = 0, touching_late = 0;
  for (std::size_t i = 0; i < pairs[0].size(); ++i)
    (pairs[0][i] < 0.12 ? touching_early : touching_late) += pairs[1][i] > 0 ? 1 : 0;
  CHECK(touching_early >= 3);
  CHECK(touching_late > 10);
  // SIGINT once the run is past 0.1 s; no periodic checkpoints: the one written at the stop.
  const std::string out = shell(std::string(FLOE_EXE) + " run " + scene + " --quiet --threads 2 --checkpoint-every 0 --out " +
                                part + " & p=$!; while ! grep -q '^0\\.1[0-9]*,' " + part +
                                "/observables.csv 2>/dev/null; do sleep 0.02; done; kill -INT $p; wait $p; echo rc=$?");
  CAPTURE(out);
  CHECK(out.find("rc=130") != std::string::npos);
  CHECK(read(fs::path(part) / "summary.json").find("\"status\": \"interrupted\"") != std::string::npos);
  REQUIRE(fs::exists(fs::path(part) / "checkpoint.h5"));
  const auto r = run_floe("resume " + part + " --quiet --threads 2");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  check_same_run(full, part, true);
}

TEST_CASE("Checkpoint.after_kill_9_at_a_random_moment_every_file_is_readable_and_resume_gives_the_same_digits") {
  const std::string scene = write_temp("ck_kill.toml", kFloeScene);
  const std::string full = fresh_dir("ck_kill_full");
  REQUIRE(run_floe("run " + scene + " --quiet --threads 2 --set output.checkpoint_every=0.02 --out " + full).exit_code == 0);
  std::mt19937 random(std::random_device{}());
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::string part = fresh_dir("ck_kill_part_" + std::to_string(attempt));
    // Killed once the first checkpoint exists, after a random further delay (0 - 0.4 s).
    const int delay_ms = std::uniform_int_distribution<int>(0, 400)(random);
    CAPTURE(delay_ms);
    const std::string out =
        shell(std::string(FLOE_EXE) + " run " + scene + " --quiet --threads 2 --set output.checkpoint_every=0.02 --out " + part +
              " & p=$!; while [ ! -e " + part + "/checkpoint.h5 ]; do sleep 0.01; done; sleep " +
              std::to_string(delay_ms / 1000.0) + "; kill -9 $p; wait $p; echo rc=$?");
    CAPTURE(out);
    // A slow kill may come after the end: after exit (rc=0), or after the run released its lock
    // (the folder is complete; only the process's exit was left), which is a finished run too.
    const bool finished = out.find("rc=0") != std::string::npos || !fs::exists(fs::path(part) / ".floe.lock");
    // Readable as the kill left them: HDF5 files open, CSVs have no ragged last line.
    for (const char* h5 : {"snapshots.h5", "bodies.h5", "checkpoint.h5"}) {
      CAPTURE(h5);
      const hid_t f = H5Fopen((fs::path(part) / h5).string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      CHECK(f >= 0);
      if (f >= 0) H5Fclose(f);
    }
    for (const char* csv : {"observables.csv", "diagnostics.csv", "bodies.csv"}) {
      CAPTURE(csv);
      CHECK(csv_whole((fs::path(part) / csv).string()));
    }
    if (finished) continue;
    const auto r = run_floe("resume " + part + " --quiet --threads 2");
    CAPTURE(r.output);
    CHECK(r.output.find("stale lock") != std::string::npos);  // the killed run's lock, reported
    REQUIRE(r.exit_code == 0);
    check_same_run(full, part, true);
  }
}

TEST_CASE("Checkpoint.a_damaged_checkpoint_or_one_of_another_version_is_refused_with_exit_2") {
  const std::string scene = write_temp("ck_bad.toml", kFluidScene);
  const std::string dir = fresh_dir("ck_bad");
  REQUIRE(run_floe("run " + scene + " --quiet --set end_time=0.05 --out " + dir).exit_code == 0);
  const fs::path ck = fs::path(dir) / "checkpoint.h5";
  const std::string good = read(ck);
  REQUIRE(good.size() > 4096);

  SUBCASE("truncated") {
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 2);
    const auto r = run_floe("resume " + dir + " --end-time 0.1 --quiet");
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("floe: cannot resume: ") != std::string::npos);
    CHECK(r.output.find("checkpoint.h5") != std::string::npos);
  }
  SUBCASE("a flipped byte in the state") {
    // Flip a byte in the middle of the largest entry whose bytes there occur once in the file
    // (a column of zeros, like a fluid-only scene's body offsets, matches the file's padding).
    std::string bad = good;
    const auto archive = engine::read_checkpoint(ck.string());
    std::vector<std::pair<std::size_t, std::string>> by_size;
    for (const auto& [key, bytes] : archive.entries) by_size.emplace_back(bytes.size(), key);
    std::sort(by_size.rbegin(), by_size.rend());
    std::size_t at = std::string::npos;
    for (const auto& [size, key] : by_size) {
      if (size < 64) break;
      const auto& bytes = archive.entries.at(key);
      const std::string needle(bytes.begin() + static_cast<long>(size / 2 - 8), bytes.begin() + static_cast<long>(size / 2 + 8));
      const auto first = bad.find(needle);
      if (first != std::string::npos && bad.find(needle, first + 1) == std::string::npos) {
        at = first;
        break;
      }
    }
    REQUIRE(at != std::string::npos);
    bad[at + 8] = static_cast<char>(bad[at + 8] ^ 0x10);
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << bad;
    const auto r = run_floe("resume " + dir + " --end-time 0.1 --quiet");
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("damaged") != std::string::npos);
  }
  SUBCASE("another floe version") {
    // The version in floe's header (the checkpoint's first 512 bytes), as another version wrote it.
    std::string bytes = read(ck);
    const std::string mine = std::string("floe_version ") + engine::floe_version() + "\n";
    const auto at = bytes.find(mine);
    REQUIRE(at != std::string::npos);
    REQUIRE(at < 512);
    bytes.replace(at, mine.size(), "floe_version 0.0.1\n");
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << bytes;
    const auto r = run_floe("resume " + dir + " --end-time 0.1 --quiet");
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("written by floe 0.0.1") != std::string::npos);
    CHECK(r.output.find(std::string("this is floe ") + engine::floe_version()) != std::string::npos);
  }
  SUBCASE("no checkpoint, an end time before the checkpoint") {
    fs::remove(ck);
    fs::remove(fs::path(dir) / "checkpoint.prev.h5");
    auto r = run_floe("resume " + dir + " --quiet");
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("holds no checkpoint.h5") != std::string::npos);
    std::ofstream(ck, std::ios::binary) << good;
    r = run_floe("resume " + dir + " --end-time 0.01 --quiet");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--end-time 0.01: the checkpoint is at t = ") != std::string::npos);
  }
}

// A checkpoint that cannot be written (a full disk, for real: /dev/full) stops the run like any
// other failed write: exit 1, the file and the OS error named, summary.json "write_failed".
TEST_CASE("Checkpoint.a_checkpoint_that_cannot_be_written_is_a_failed_write") {
  if (!fs::exists("/dev/full")) return;  // not Linux
  const std::string scene = write_temp("ck_full.toml", kFluidScene);
  const std::string dir = fresh_dir("ck_full");
  fs::create_symlink("/dev/full", fs::path(dir) / "checkpoint.h5.tmp");
  const auto r = run_floe("run " + scene + " --quiet --set end_time=0.05 --out " + dir);
  CAPTURE(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("checkpoint.h5.tmp") != std::string::npos);
  CHECK(r.output.find("No space left on device") != std::string::npos);
  CHECK(read(fs::path(dir) / "summary.json").find("\"status\": \"write_failed\"") != std::string::npos);
}
