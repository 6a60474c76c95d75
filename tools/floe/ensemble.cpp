// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "tools/floe/ensemble.hpp"

#include "engine/ensemble/statistics.hpp"
#include "engine/io/json_writer.hpp"
#include "engine/io/summary_reader.hpp"
#include "engine/run/simulation.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

extern char** environ;

namespace floe_cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;
// The running members, for the signal handler to pass a stop on (a SIGTERM sent to the ensemble
// alone would otherwise leave them running).
constexpr std::size_t kMostJobs = 256;
volatile pid_t g_children[kMostJobs] = {};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Whole or absent: written beside the target and renamed over it.
void write_text(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw engine::WriteError(tmp, "cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw engine::WriteError(path, fmt::format("cannot replace ({})", ec.message()));
}

/// The floe executable the members run: /proc/self/exe, else the path it was started by (argv[0],
/// looked up in PATH when it holds no '/').
/// FLOE_IGNORE_PROC_SELF_EXE=1 skips /proc (the tests take the other way without hiding /proc).
std::string self_exe(const std::string& argv0) {
  char buf[4096];
  const char* skip = std::getenv("FLOE_IGNORE_PROC_SELF_EXE");
  const ssize_t n = skip && std::string(skip) == "1" ? -1 : readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n > 0) return std::string(buf, engine::as_size(n));
  namespace fs = std::filesystem;
  std::error_code ec;
  auto runnable = [](const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p); };
  if (argv0.find('/') != std::string::npos) {
    if (runnable(argv0)) return fs::absolute(argv0, ec).string();
  } else if (const char* path = std::getenv("PATH")) {
    const std::string dirs = path;
    for (std::size_t at = 0; at <= dirs.size();) {
      const auto end = std::min(dirs.find(':', at), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(at, end - at)) / argv0;
      if (end > at && runnable(candidate)) return candidate.string();
      at = end + 1;
    }
  }
  throw engine::EnvironmentError(fmt::format("cannot find the floe executable to run the members with: /proc/self/exe cannot "
                                             "be read (is /proc mounted?) and '{}' is not a runnable file; start floe by its "
                                             "path, e.g. build/floe", argv0));
}

struct Member {
  long index = 0;
  std::string dir, log, plan;  ///< plan: member.json's text
  std::vector<std::string> overrides;
  std::vector<double> numbers;
  std::string status = "not run";
  pid_t pid = 0;
};

/// `floe run` of the member's scene, or `floe resume` of the member's folder when `resume`.
pid_t spawn_member(const std::string& exe, const Member& m, const EnsembleOptions& opt, int threads, bool resume) {
  std::vector<std::string> args = {exe, resume ? "resume" : "run"};
  if (resume) {
    args.insert(args.end(), {m.dir, "--threads", std::to_string(threads), "--quiet"});
  } else {
    args.insert(args.end(), {opt.scene, "--out", m.dir, "--threads", std::to_string(threads), "--quiet", "--overwrite"});
    for (const auto& o : opt.overrides) args.insert(args.end(), {"--set", o});
    for (const auto& o : m.overrides) args.insert(args.end(), {"--set", o});
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, m.log.c_str(), O_WRONLY | O_CREAT | (resume ? O_APPEND : O_TRUNC),
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start member {} ({})", m.index, std::strerror(rc)));
  return pid;
}

std::string status_of(int wait_status) {
  if (WIFSIGNALED(wait_status)) return fmt::format("killed by signal {}", WTERMSIG(wait_status));
  switch (WEXITSTATUS(wait_status)) {
    case 0: return "done";
    case 1: return "failed";
    case 2: return "refused";
    case 130: return "interrupted";
    default: return fmt::format("exit {}", WEXITSTATUS(wait_status));
  }
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "nan"; }

}  // namespace

void request_ensemble_stop() {
  g_stop = 1;
  for (std::size_t i = 0; i < kMostJobs; ++i)
    if (const pid_t pid = g_children[i]; pid > 0) kill(pid, SIGINT);  // async-signal-safe
}

int run_ensemble(const EnsembleOptions& opt, const engine::SystemRegistry& registry) {
  engine::LoadOptions load, resolve;
  resolve.ensemble = true;  // the varied keys' base values
  auto base = std::make_unique<engine::Simulation>(opt.scene, opt.overrides, registry, resolve);
  engine::EnsembleSpec spec = base->scene().ensemble;
  base.reset();
  if (!opt.only.empty()) {
    std::string keys;
    for (const auto& e : spec.vary) keys += (keys.empty() ? "" : ", ") + e.key;
    for (const auto& k : opt.only)
      if (std::none_of(spec.vary.begin(), spec.vary.end(), [&](const auto& e) { return e.key == k; }))
        throw engine::SceneError(fmt::format("--only {}: {} varies no such key; accepted: {}", k, opt.scene, keys));
    std::erase_if(spec.vary, [&](const auto& e) { return std::find(opt.only.begin(), opt.only.end(), e.key) == opt.only.end(); });
  }
  if (!spec.declared())
    throw engine::SceneError(fmt::format("{}: no [[ensemble.vary]] table: an ensemble needs at least one key that varies "
                                         "(scenes/README.md, \"Ensembles\")", opt.scene));
  const long members = opt.members.value_or(spec.members);
  if (members < 1)
    throw engine::SceneError(fmt::format("{}: how many members? give --members N or [ensemble] members = N", opt.scene));
  const std::uint64_t seed = opt.seed.value_or(spec.seed);

  // Prove the bounds before anything runs: the ends of every entry, then every member's scene.
  std::vector<Member> list;
  for (long m = 0; m < members; ++m) {
    Member mem;
    mem.index = m;
    const auto draw = engine::draw_member(spec, seed, m);
    mem.overrides = draw.overrides(spec);
    mem.numbers = draw.varied_numbers(spec);
    mem.dir = fmt::format("{}/member_{:03}", opt.out_dir, m);
    mem.log = mem.dir + ".log";
    engine::JsonWriter j;
    j.field("scene", opt.scene).field("member", m).field("seed", seed);
    j.array("set");
    for (const auto& o : opt.overrides) j.element(o);
    for (const auto& o : mem.overrides) j.element(o);
    j.close();
    mem.plan = j.finish();
    list.push_back(std::move(mem));
  }
  const auto corners = engine::bound_corners(spec);
  if (!opt.quiet)
    engine::print_stdout("floe ensemble: {} members of {}, seed {}; checking {} scenes at the ends of the bounds and {} members' scenes\n",
               members, opt.scene, seed, corners.size(), members);
  auto build = [&](const std::vector<std::string>& extra, const std::string& what) {
    std::vector<std::string> o = opt.overrides;
    o.insert(o.end(), extra.begin(), extra.end());
    try {
      engine::Simulation sim(opt.scene, o, registry, load);
    } catch (const engine::SceneError& e) {
      throw engine::SceneError(fmt::format("{}: the scene is refused there, so the bounds are too wide: {}", what, e.what()));
    }
  };
  for (const auto& c : corners) build(c.overrides, c.description);
  for (const auto& m : list) build(m.overrides, fmt::format("member {}", m.index));
  if (opt.dry_run) {
    for (const auto& m : list) {
      engine::print_stdout("member {:3}:", m.index);
      for (const auto& o : m.overrides) engine::print_stdout(" --set '{}'", o);
      engine::print_stdout("\n");
    }
    engine::print_stdout("bounds proven; nothing run (--dry-run)\n");
    return 0;
  }

  std::error_code ec;
  // A run's folder is not an ensemble's: its files would sit among the members' folders.
  for (const char* mark : {".floe.files", "summary.json", "diagnostics.csv", "checkpoint.h5"})
    if (std::filesystem::exists(std::filesystem::path(opt.out_dir) / mark, ec))
      throw engine::SceneError(fmt::format("--out {}: holds a run of floe ({}); an ensemble writes a folder of member runs "
                                           "and its tables: give another folder", opt.out_dir, mark));
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) throw engine::SceneError(fmt::format("--out {}: cannot create the folder ({})", opt.out_dir, ec.message()));

  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = std::min(static_cast<int>(kMostJobs), opt.jobs > 0 ? opt.jobs : std::max(1, cores / 2));
  const int threads = std::max(1, cores / jobs);
  const std::string exe = self_exe(opt.argv0);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  auto finish = [&](pid_t pid, int ws) {
    Member& m = list[running.at(pid)];
    running.erase(pid);
    for (auto& c : g_children)
      if (c == pid) c = 0;
    m.status = status_of(ws);
    if (m.status == "done") write_text(m.dir + "/member.json", m.plan);
    ++done;
    if (!opt.quiet) engine::print_stdout("member {:3} {} ({}/{})\n", m.index, m.status, done, list.size());
    std::fflush(stdout);
  };
  while (next < list.size() || !running.empty()) {
    while (!g_stop && next < list.size() && static_cast<int>(running.size()) < jobs) {
      Member& m = list[next++];
      // A member that finished with the same values in an earlier try is kept.
      if (read_text(m.dir + "/member.json") == m.plan && engine::read_run_summary(m.dir + "/summary.json").status == "done") {
        m.status = "done";
        ++done;
        if (!opt.quiet) engine::print_stdout("member {:3} kept from an earlier run ({}/{})\n", m.index, done, list.size());
        continue;
      }
      // A member stopped part-way (Ctrl-C, a kill) with the same values goes on from its
      // checkpoint; any other is run afresh. The plan beside the folder says which values it has.
      const std::string plan_file = m.dir + ".plan.json";
      const bool resume = read_text(plan_file) == m.plan && std::filesystem::exists(m.dir + "/checkpoint.h5");
      std::filesystem::remove(m.dir + "/member.json", ec);
      if (!resume) write_text(plan_file, m.plan);
      if (!opt.quiet && resume) engine::print_stdout("member {:3} resumed from its checkpoint\n", m.index);
      m.pid = spawn_member(exe, m, opt, threads, resume);
      for (auto& c : g_children)
        if (c == 0) {
          c = m.pid;
          break;
        }
      running[m.pid] = engine::as_size(&m - list.data());
    }
    if (running.empty()) break;
    int ws = 0;
    const pid_t pid = waitpid(-1, &ws, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (running.count(pid)) finish(pid, ws);
  }

  // One row per member; a member that did not finish has its sampled numbers and NaN observables.
  std::vector<std::string> number_names, observable_names;
  for (const auto& e : spec.vary)
    for (auto& n : e.column_names()) number_names.push_back(n);
  std::vector<std::map<std::string, double>> observed(list.size());
  // Each member's particle counts: members whose perturbed numbers move solids against the
  // fluid lattice can start with different amounts of fluid (a block shifted by a fraction of
  // a spacing takes or leaves a column of water), which the table must show beside the result.
  std::vector<std::string> kind_names;
  std::vector<std::map<std::string, double>> counted(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].status != "done") continue;
    const auto summary = engine::read_run_summary(list[i].dir + "/summary.json");
    for (const auto& [kind, n] : summary.particles) {
      if (kind == "total") continue;
      if (std::find(kind_names.begin(), kind_names.end(), kind) == kind_names.end()) kind_names.push_back(kind);
      counted[i][kind] = static_cast<double>(n);
    }
    for (const auto& [name, v] : summary.observables) {
      if (std::find(observable_names.begin(), observable_names.end(), name) == observable_names.end())
        observable_names.push_back(name);
      observed[i][name] = v;
    }
  }
  std::string csv = "member,status";
  for (const auto& n : number_names) csv += "," + n;
  for (const auto& k : kind_names) csv += ",particles_" + k;
  for (const auto& n : observable_names) csv += "," + n;
  csv += "\n";
  for (std::size_t i = 0; i < list.size(); ++i) {
    csv += fmt::format("{},{}", list[i].index, list[i].status);
    for (double x : list[i].numbers) csv += "," + fmt::format("{:.17g}", x);
    for (const auto& k : kind_names)
      csv += "," + csv_number(counted[i].count(k) ? counted[i][k] : std::numeric_limits<double>::quiet_NaN());
    for (const auto& n : observable_names)
      csv += "," + csv_number(observed[i].count(n) ? observed[i][n] : std::numeric_limits<double>::quiet_NaN());
    csv += "\n";
  }
  write_text(opt.out_dir + "/ensemble.csv", csv);

  std::size_t finished = 0;
  for (const auto& m : list) finished += m.status == "done";
  engine::JsonWriter j;
  j.field("scene", opt.scene).field("members", members).field("seed", seed).field("finished", finished);
  j.array("set", true);
  for (const auto& o : opt.overrides) j.element(o);
  j.close();
  j.array("vary");
  for (const auto& e : spec.vary) {
    j.element_object()
        .field("key", e.key)
        .field("distribution", e.distribution == engine::VaryEntry::Distribution::Normal ? "normal" : "uniform")
        .field("width", e.width)
        .field("mode", e.mode == engine::VaryEntry::Mode::Scale ? "scale" : "add")
        .field("draws", e.one_draw ? "one" : "each");
    if (e.bounds) j.array("bounds", true).element(e.bounds->first).element(e.bounds->second).close();
    j.close();
  }
  j.close();
  j.object("statistics");
  for (const auto& n : observable_names) {
    std::vector<double> v;
    for (std::size_t i = 0; i < list.size(); ++i)
      if (observed[i].count(n)) v.push_back(observed[i][n]);
    const auto s = engine::summarise(v);
    j.object(n, true)
        .field("n", s.n)
        .field("mean", s.mean)
        .field("sd", s.sd)
        .field("min", s.min)
        .field("max", s.max)
        .field("q10", s.q10)
        .field("q50", s.q50)
        .field("q90", s.q90)
        .close();
  }
  j.close();
  write_text(opt.out_dir + "/ensemble.json", j.finish());
  if (!opt.quiet)
    engine::print_stdout("{} of {} members done; {}/ensemble.csv and ensemble.json\n", finished, list.size(), opt.out_dir);
  if (g_stop) return 130;
  return finished == list.size() ? 0 : 1;
}

}  // namespace floe_cli
