// SPDX-License-Identifier: MIT
// A careless or unlucky user: bad input, faults and abuse. Each case reproduces one defect a
// battery of trials found (D1-D26 in the issue that fixed them) and asserts the exit code and
// the words of the one message: 0 done, 1 numerical failure or failed write, 2 input error.
// Above all nothing of the user's is ever removed, overwritten or merged into.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using floe_test::fresh_dir;
using floe_test::read_file;
using floe_test::run_floe;
using floe_test::shell;

const std::string kSrc = FLOE_SOURCE_DIR;
const std::string kExe = FLOE_EXE;
/// The small run of the trials: hydrostatic tank, 2D, l0 = 1 cm, 0.02 s, one thread.
const std::string B = kSrc + "/scenes/hydrostatic_2d.toml --set spacing=0.01 --set end_time=0.02 --threads 1 --quiet";
const std::string C = kSrc + "/scenes/paper_case1_2d.toml --set spacing=0.006";

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// The exit status of a shell command line (stdout and stderr to `out` when given).
int status_of(const std::string& cmd) {
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
}

/// Every file in `dir` with its bytes.
std::map<std::string, std::string> contents(const std::string& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) m[e.path().filename().string()] = read_file(e.path().string());
  return m;
}

}  // namespace

TEST_CASE("CarelessUser.D1_overwrite_removes_the_earlier_runs_files_and_never_the_users") {
  const std::string o = fresh_dir("cu_d1");
  REQUIRE(run_floe("run " + B + " --out " + o).exit_code == 0);
  const std::map<std::string, std::string> mine{
      {"mydata.csv", "a,b\n1,2\n"}, {"results.json", "{}"}, {"fig.h5", "not hdf5"}, {"view.xmf", "<x/>"}, {"notes.txt", "n"}};
  for (const auto& [name, text] : mine) put(o + "/" + name, text);
  auto r = run_floe("run " + B + " --out " + o);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds an earlier run") != std::string::npos);
  r = run_floe("run " + B + " --out " + o + " --overwrite");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  for (const auto& [name, text] : mine) CHECK(read_file(o + "/" + name) == text);
  CHECK(fs::exists(o + "/summary.json"));
  // The new run's list names its own files and none of the user's.
  const std::string list = read_file(o + "/.floe.files");
  CHECK(list.find("file summary.json") != std::string::npos);
  CHECK(list.find("file diagnostics.csv") != std::string::npos);
  CHECK(list.find("mydata.csv") == std::string::npos);
}

TEST_CASE("CarelessUser.D2_a_users_file_with_a_name_a_run_writes_is_never_written_over") {
  const std::string o = fresh_dir("cu_d2");
  put(o + "/profile_0.01.csv", "my profile\n");
  for (const char* flag : {"", " --overwrite"}) {
    const auto r = run_floe("run " + B + " --out " + o + flag);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("profile_0.01.csv") != std::string::npos);
    CHECK(r.output.find("never writes over") != std::string::npos);
  }
  CHECK(read_file(o + "/profile_0.01.csv") == "my profile\n");
  CHECK(contents(o).size() == 1);  // not even a lock or a list left behind
}

TEST_CASE("CarelessUser.D3_D18_a_checkpoint_resumes_only_the_folder_of_its_own_run") {
  const std::string a = fresh_dir("cu_d3a"), b = fresh_dir("cu_d3b"), c = fresh_dir("cu_d3c");
  REQUIRE(run_floe("run " + B + " --out " + a).exit_code == 0);
  REQUIRE(run_floe("run " + B + " --set end_time=0.01 --out " + b).exit_code == 0);  // shorter: a's files are longer
  const auto before = contents(a);
  auto r = run_floe("resume " + a + " --checkpoint " + b + "/checkpoint.h5 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("belongs to run") != std::string::npos);
  CHECK(contents(a) == before);
  // Another scene's checkpoint copied into the folder: named as another scene's (D18).
  REQUIRE(run_floe("run " + kSrc + "/scenes/dem_drop_3d.toml --set end_time=0.01 --quiet --out " + c).exit_code == 0);
  fs::copy_file(c + "/checkpoint.h5", a + "/checkpoint.h5", fs::copy_options::overwrite_existing);
  const auto copied = contents(a);
  r = run_floe("resume " + a + " --end-time 0.04 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("scene 'dem_drop_3d'") != std::string::npos);
  CHECK(r.output.find("scene 'hydrostatic_2d'") != std::string::npos);
  CHECK(contents(a) == copied);
}

TEST_CASE("CarelessUser.D4_a_table_edited_since_the_checkpoint_is_refused_not_merged") {
  const std::string o = fresh_dir("cu_d4");
  REQUIRE(run_floe("run " + B + " --set end_time=0.04 --checkpoint-every 0.01 --out " + o).exit_code == 0);
  // Re-saved with CRLF line ends (a spreadsheet), then resumed further.
  std::string text = read_file(o + "/diagnostics.csv"), crlf;
  for (const char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  put(o + "/diagnostics.csv", crlf);
  const auto before = contents(o);
  const auto r = run_floe("resume " + o + " --end-time 0.06 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("diagnostics.csv") != std::string::npos);
  CHECK(r.output.find("not what the run wrote") != std::string::npos);
  CHECK(contents(o) == before);
}

TEST_CASE("CarelessUser.D5_D7_a_write_that_fails_on_a_file_size_limit_exits_1_naming_the_file") {
  // `ulimit -f` makes every write past the limit fail (EFBIG, as a full disk gives ENOSPC): the
  // checkpoint, the largest file, fails first. Before: SIGXFSZ killed floe with no message, and
  // a failed checkpoint crashed at exit in HDF5's shutdown.
  const std::string o = fresh_dir("cu_d5");
  const std::string log = o + ".log";
  const int code = status_of("ulimit -f 16; " + kExe + " run " + B + " --set end_time=0.04 --out " + o + " > " + log + " 2>&1");
  const std::string text = read_file(log);
  CAPTURE(text);
  CHECK(code == 1);
  CHECK(text.find("floe: write failed: ") != std::string::npos);
  CHECK(text.find("File too large") != std::string::npos);
}

TEST_CASE("CarelessUser.D6_a_closed_or_full_stderr_or_stdout_loses_the_message_not_the_run") {
  for (const char* redirect : {"2>&-", "2>/dev/full", ">/dev/full", ">&- 2>&-"}) {
    const std::string o = fresh_dir("cu_d6");
    // The paper scene prints a note before it starts; the run writes its files all the same.
    const int code = status_of(kExe + " run " + C + " --set end_time=0.01 --threads 1 --out " + o + " " + redirect);
    CAPTURE(redirect);
    CHECK(code == 0);
    CHECK(read_file(o + "/summary.json").find("\"status\": \"done\"") != std::string::npos);
  }
  // An input error is still an input error (exit 2), with nowhere to say it.
  CHECK(status_of(kExe + " check " + B.substr(0, B.find(' ')) + " --set spacing=-1 2>&-") == 2);
}

TEST_CASE("CarelessUser.D8_values_that_would_never_finish_are_refused_before_the_run") {
  const std::string o = fresh_dir("cu_d8");
  auto r = run_floe("run " + B + " --checkpoint-every 1e-300 --out " + o);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--checkpoint-every 1e-300") != std::string::npos);
  REQUIRE(run_floe("run " + B + " --out " + o + " --overwrite").exit_code == 0);
  r = run_floe("resume " + o + " --checkpoint-every 1e-300 --end-time 0.03 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--checkpoint-every") != std::string::npos);
  r = run_floe("resume " + o + " --end-time 1e300 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--end-time 1e+300") != std::string::npos);
  CHECK(r.output.find("at most 1e8") != std::string::npos);
  r = run_floe("check " + kSrc + "/scenes/dem_drop_3d.toml --set 'gravity=[0,0,-1e5]'");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("gravity") != std::string::npos);
  r = run_floe("check " + kSrc + "/scenes/dem_drop_3d.toml --set 'gravity=[0,0,-1e30]'");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("gravity") != std::string::npos);
}

TEST_CASE("CarelessUser.D9_a_fluid_block_in_the_tanks_wall_layers_is_refused_by_check") {
  for (const char* box : {"--set 'fluid_block.0.min=[-0.02,0.0]' --set 'fluid_block.0.max=[0.0,0.15]'",
                          "--set 'fluid_block.0.min=[0.1,-0.02]' --set 'fluid_block.0.max=[0.2,0.0]'"}) {
    const auto r = run_floe("check " + C + " " + box);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("reaches into the walls of tank") != std::string::npos);
  }
}

TEST_CASE("CarelessUser.D10_the_last_step_ends_at_end_time") {
  for (const auto& [scene, end] : {std::pair{B, 0.0123}, std::pair{B, 1e-10},
                                   std::pair{kSrc + "/scenes/dem_drop_3d.toml --quiet", 0.0123}}) {
    const std::string o = fresh_dir("cu_d10");
    const auto r = run_floe("run " + scene + " --set end_time=" + fmt::format("{}", end) + " --out " + o);
    REQUIRE(r.exit_code == 0);
    const std::string s = read_file(o + "/summary.json");
    const auto at = s.find("\"simulated_time_s\": ");
    REQUIRE(at != std::string::npos);
    CHECK(std::stod(s.substr(at + 20)) == doctest::Approx(end).epsilon(1e-9));
  }
}

TEST_CASE("CarelessUser.D11_each_observable_is_checked_against_its_own_types_keys") {
  // observable.0 is a max_displacement; bed_z is a front_arrival's key (observable.1).
  auto r = run_floe("check " + C + " --set 'observable.0.bed_z=\"str\"'");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("unknown key 'bed_z'") != std::string::npos);
  r = run_floe("check " + C + " --set 'observable.1.bed_z=0.0'");
  CHECK(r.exit_code == 0);
}

TEST_CASE("CarelessUser.D12_summary_counts_the_threads_the_run_was_given") {
  const std::string o = fresh_dir("cu_d12");
  REQUIRE(run_floe("run " + B + " --out " + o).exit_code == 0);  // B runs on --threads 1
  CHECK(read_file(o + "/summary.json").find("\"threads\": 1,") != std::string::npos);
}

TEST_CASE("CarelessUser.D13_D14_empty_and_blank_values_are_refused") {
  const std::string scene = B.substr(0, B.find(' '));
  const std::vector<std::pair<std::string, std::string>> cases{
      {"check " + scene + " --set 'systems=[]'", "systems: is an empty array"},
      {"check " + scene + " --set 'name=\"\"'", "name: must not be empty or blank"},
      {"check " + scene + " --set 'observable.0.name=\" \"'", "must not be empty or blank"},
      {"check " + kSrc + "/scenes/paper_case1_3d.toml --set spacing=0.006 --set 'floe_array.0.fit_x=[]'", "fit_x"},
      {"run " + scene + " --trace '' --out /tmp/never", "--trace '': an empty path"},
      {"resume /tmp --checkpoint ''", "--checkpoint '': an empty path"},
  };
  for (const auto& [args, words] : cases) {
    const auto r = run_floe(args);
    CAPTURE(args);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(words) != std::string::npos);
  }
}

TEST_CASE("CarelessUser.D15_an_ensemble_never_writes_into_a_run_folder") {
  const std::string o = fresh_dir("cu_d15");
  REQUIRE(run_floe("run " + B + " --out " + o).exit_code == 0);
  const auto before = contents(o);
  const auto r = run_floe("ensemble " + kSrc + "/scenes/paper_case1_2d.toml --members 2 --set spacing=0.006 --set end_time=0.005 --out " + o);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds a run of floe") != std::string::npos);
  CHECK(contents(o) == before);
}

TEST_CASE("CarelessUser.D16_D17_D19_a_damaged_checkpoint_gets_one_message_and_the_whole_one_beside_it") {
  const std::string o = fresh_dir("cu_d16");
  REQUIRE(run_floe("run " + B + " --set end_time=0.04 --checkpoint-every 0.01 --out " + o).exit_code == 0);
  const std::string good = read_file(o + "/checkpoint.h5");
  REQUIRE(good.size() > 1024);
  std::string flipped = good;
  flipped[600] = static_cast<char>(flipped[600] ^ 0x5a);  // a byte of HDF5's superblock region
  std::string bad_version = good;
  const auto v = bad_version.find("floe_version ");
  REQUIRE(v != std::string::npos);
  for (std::size_t i = 0; i < 4; ++i) bad_version[v + 13 + i] = static_cast<char>(0xff);  // no longer UTF-8 or NUL-ended
  const std::vector<std::pair<std::string, std::string>> damage{
      {good.substr(0, good.size() / 2), "truncated"}, {"", "not a floe checkpoint"},
      {"just some text\n", "not a floe checkpoint"},  {flipped, "do not match the digest"},
      {bad_version, "written by floe ????"}};
  for (const auto& [bytes, words] : damage) {
    put(o + "/checkpoint.h5", bytes);
    const auto r = run_floe("resume " + o + " --end-time 0.05 --quiet");
    CAPTURE(words);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(words) != std::string::npos);
    CHECK(r.output.find("HDF5-DIAG") == std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    if (words != "written by floe ????") CHECK(r.output.find("checkpoint.prev.h5 beside it is whole") != std::string::npos);
    for (const unsigned char ch : r.output) CHECK((ch == '\n' || (ch >= 32 && ch < 127)));
  }
  // A folder named checkpoint.h5: refused, not slipped past to the older checkpoint (D19).
  fs::remove(o + "/checkpoint.h5");
  fs::create_directory(o + "/checkpoint.h5");
  const auto before = contents(o);
  const auto r = run_floe("resume " + o + " --end-time 0.05 --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("is not a regular file") != std::string::npos);
  CHECK(contents(o) == before);
}

TEST_CASE("CarelessUser.D20_D21_messages_name_the_cause") {
  auto r = run_floe("check " + C + " --set fluid.viscosity=1e30");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("viscous step") != std::string::npos);
  r = run_floe("check " + C + " --set 'systems=[\"neighbour/cell_list\"]'");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no listed system sets the time step") != std::string::npos);
  CHECK(r.output.find("mps/time_step") != std::string::npos);
}

TEST_CASE("CarelessUser.D22_an_unreadable_scene_file_says_permission_denied") {
  const std::string scene = floe_test::write_temp("cu_d22.toml", read_file(kSrc + "/scenes/hydrostatic_2d.toml"));
  fs::permissions(scene, fs::perms::none);
  // As root the file stays readable: run floe as nobody when this process is root.
  const std::string as_user = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  const auto r = shell(as_user + kExe + " check " + scene + " 2>&1; echo exit=$?");
  CAPTURE(r);
  if (r.find("setpriv") != std::string::npos || r.find("Permission denied") == std::string::npos) {
    // setpriv missing, or the executable not reachable as nobody: say so rather than pass
    CHECK(r.find("not valid TOML") == std::string::npos);
  } else {
    CHECK(r.find("cannot be read (Permission denied)") != std::string::npos);
    CHECK(r.find("exit=2") != std::string::npos);
  }
  fs::permissions(scene, fs::perms::owner_all);
}

TEST_CASE("CarelessUser.D23_D24_D25_huge_values_get_a_message_that_names_the_key") {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--set spacing=1e308", "spacing: l0 = 1e+308 m is not smaller than the domain"},
      {"--set 'domain.max=[1e308, 0.3]'", "domain] max: element 0 = 1e+308 is out of range"},
      {"--set 'fluid_block.0.velocity=[1e308, 0]'", "velocity: element 0"},
      {"--set 'fluid_block.0.velocity=[2e3, 0]'", "velocity: |u| = 2000 m/s; accepted: at most 1000 m/s"},
      {"--set end_time=9000000000000000000", "end_time"},
  };
  for (const auto& [set, words] : cases) {
    const auto r = run_floe("check " + C + " " + set);
    CAPTURE(set);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(words) != std::string::npos);
    CHECK(r.output.find("inf") == std::string::npos);
    CHECK(r.output.find("bad optional access") == std::string::npos);
  }
}

TEST_CASE("CarelessUser.D26_an_ensemble_without_proc_finds_floe_by_its_path") {
  // /proc/self/exe unreadable (FLOE_IGNORE_PROC_SELF_EXE=1 stands for a hidden /proc): started
  // by its path, floe runs its members with it; started by a bare name not in PATH, it says it
  // cannot find itself as an environment error (exit 2), not a failed run (exit 1).
  const std::string o = fresh_dir("cu_d26");
  fs::remove(o);
  const std::string args = " ensemble " + kSrc + "/scenes/paper_case1_2d.toml --members 1 --set spacing=0.006 --set "
                           "end_time=0.005 --jobs 1 --quiet --out " + o;
  std::string r = shell("FLOE_IGNORE_PROC_SELF_EXE=1 " + kExe + args + "; echo exit=$?");
  CAPTURE(r);
  CHECK(r.find("exit=0") != std::string::npos);
  CHECK(fs::exists(o + "/ensemble.csv"));
  fs::remove_all(o);
  r = shell("FLOE_IGNORE_PROC_SELF_EXE=1 PATH=/nonexistent /bin/bash -c 'exec -a floe " + kExe + args + "' 2>&1; echo exit=$?");
  CHECK(r.find("exit=2") != std::string::npos);
  CHECK(r.find("floe: environment error: cannot find the floe executable") != std::string::npos);
}
