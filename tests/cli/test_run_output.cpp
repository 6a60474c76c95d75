// SPDX-License-Identifier: MIT
// No run is lost or hidden: a folder a live run holds is refused at once, an earlier run's files
// are never mixed with a new run's (--overwrite removes them), a failed write stops the run with
// exit 1 naming the file and the OS error (summary.json "write_failed"), and a closed terminal
// (SIGHUP) ends the run like Ctrl-C, with its summary.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using floe_test::run_floe;
using floe_test::fresh_dir;
using floe_test::shell;
using floe_test::write_temp;

namespace {
std::string read(const fs::path& p) { return floe_test::read_file(p.string()); }
}  // namespace

namespace {

// 2D, 1 cm, 0.03 s: about a second.
const std::string kScene = R"(dimension = 2
spacing = 0.01
end_time = 0.03
[domain]
min = [-0.05, -0.05]
max = [0.25, 0.25]
[time]
max_velocity = 1.0
[[tank]]
min = [0.0, 0.0]
max = [0.2, 0.2]
[[fluid_block]]
min = [0.0, 0.0]
max = [0.1, 0.1]
[output]
every = 0.01
snapshots = false
[[observable]]
type = "volume_error"
name = "volume_error"
)";




}  // namespace

TEST_CASE("RunOutput.a_folder_a_live_run_holds_is_refused_at_once_and_a_stale_lock_taken_over") {
  const std::string scene = write_temp("lock.toml", kScene);
  const std::string dir = fresh_dir("locked_out");
  {
    // This test process holds the lock, as a running floe would.
    const int fd = ::open((fs::path(dir) / ".floe.lock").c_str(), O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
    const std::string pid = std::to_string(::getpid()) + "\n";
    REQUIRE(::write(fd, pid.data(), pid.size()) == static_cast<ssize_t>(pid.size()));
    const auto r = run_floe("run " + scene + " --quiet --out " + dir);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("another run (pid " + std::to_string(::getpid()) + ") is writing to this folder") != std::string::npos);
    CHECK(!fs::exists(fs::path(dir) / "diagnostics.csv"));  // touched nothing
    ::close(fd);
  }
  // The lock file is still there, but nobody holds it: the run that wrote it is dead.
  std::ofstream(fs::path(dir) / ".floe.lock") << "999999\n";
  const auto r = run_floe("run " + scene + " --quiet --out " + dir);
  CAPTURE(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("took over a stale lock of pid 999999") != std::string::npos);
  CHECK(!fs::exists(fs::path(dir) / ".floe.lock"));  // released at exit
}

TEST_CASE("RunOutput.an_earlier_run_is_refused_unless_overwrite_which_removes_its_files") {
  const std::string scene = write_temp("again.toml", kScene);
  const std::string dir = fresh_dir("again_out");
  REQUIRE(run_floe("run " + scene + " --quiet --out " + dir).exit_code == 0);
  std::ofstream(fs::path(dir) / "profile_9.99.csv") << "x,z\n";  // as an earlier scene's observer left it,
  std::ofstream(fs::path(dir) / ".floe.files", std::ios::app) << "file profile_9.99.csv\n";  // listed by that run
  std::ofstream(fs::path(dir) / "snapshots.h5.rebuild.tmp") << "x";  // as a resume killed while rebuilding left it
  std::ofstream(fs::path(dir) / ".floe.files", std::ios::app) << "file snapshots.h5.rebuild.tmp\n";
  std::ofstream(fs::path(dir) / "notes.txt") << "mine\n";
  const auto before = read(fs::path(dir) / "summary.json");
  auto r = run_floe("run " + scene + " --quiet --out " + dir);
  CAPTURE(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds an earlier run") != std::string::npos);
  CHECK(r.output.find("--overwrite") != std::string::npos);
  CHECK(read(fs::path(dir) / "summary.json") == before);  // untouched
  r = run_floe("run " + scene + " --quiet --overwrite --out " + dir);
  CHECK(r.exit_code == 0);
  CHECK(!fs::exists(fs::path(dir) / "profile_9.99.csv"));  // nothing of the earlier run is left beside the new one
  CHECK(!fs::exists(fs::path(dir) / "snapshots.h5.rebuild.tmp"));
  CHECK(fs::exists(fs::path(dir) / "notes.txt"));          // what floe did not write stays
  CHECK(read(fs::path(dir) / "summary.json").find("\"status\": \"done\"") != std::string::npos);
}

// A full disk, for real: /dev/full answers every write with ENOSPC. Each output file in turn is
// a link to it; the run must stop with exit 1 naming that file and the OS error, without
// HDF5's error stack, and say "write_failed" in summary.json.
TEST_CASE("RunOutput.a_failed_write_stops_the_run_naming_the_file_and_the_os_error") {
  if (!fs::exists("/dev/full")) return;  // not Linux
  const std::string scene = write_temp("full.toml", kScene);
  for (const char* file : {"diagnostics.csv", "observables.csv", "snapshots.h5"}) {
    CAPTURE(file);
    const std::string dir = fresh_dir(std::string("full_") + file);
    fs::create_symlink("/dev/full", fs::path(dir) / file);
    const std::string extra = std::string(file) == "snapshots.h5" ? " --set output.snapshots=true" : "";
    const auto r = run_floe("run " + scene + " --quiet --out " + dir + extra);
    CAPTURE(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("floe: write failed: ") != std::string::npos);
    CHECK(r.output.find(file) != std::string::npos);
    CHECK(r.output.find("HDF5-DIAG") == std::string::npos);
    CHECK(r.output.find("No space left on device") != std::string::npos);
    const auto summary = read(fs::path(dir) / "summary.json");
    CHECK(summary.find("\"status\": \"write_failed\"") != std::string::npos);
  }
}

TEST_CASE("RunOutput.sighup_ends_the_run_with_its_summary_and_an_unwritable_trace_is_refused_before_step_1") {
  // Long enough that the hang-up comes mid-run: 2 simulated seconds.
  const std::string scene = write_temp("hangup.toml", kScene);
  const std::string dir = fresh_dir("hangup_out");
  const std::string out = shell(std::string(FLOE_EXE) + " run " + scene + " --quiet --set end_time=2 --out " + dir +
                                " & p=$!; while [ ! -s " + dir + "/diagnostics.csv ]; do sleep 0.05; done; kill -HUP $p; wait $p; "
                                "echo rc=$?");
  CAPTURE(out);
  CHECK(out.find("rc=130") != std::string::npos);
  CHECK(read(fs::path(dir) / "summary.json").find("\"status\": \"interrupted\"") != std::string::npos);

  const auto r = run_floe("run " + scene + " --quiet --out " + fresh_dir("trace_out") + " --trace /proc/floe/trace.json");
  CAPTURE(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--trace '/proc/floe/trace.json': cannot be written") != std::string::npos);
}
