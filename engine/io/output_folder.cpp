// SPDX-License-Identifier: MIT
#include "engine/io/output_folder.hpp"

#include "engine/core/error.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace engine {

namespace fs = std::filesystem;

namespace {

std::string shown(const std::string& dir) {
  return dir.size() > 120 ? fmt::format("{}... ({} characters)", dir.substr(0, 100), dir.size()) : dir;
}

/// Files every run writes first (diagnostics at step 1, snapshots at t = 0) or last (summary):
/// one of them as a regular file means the folder holds a run.
bool holds_a_run(const fs::path& dir) {
  std::error_code ec;
  for (const char* name : {"summary.json", "diagnostics.csv", "observables.csv", "snapshots.h5", "bodies.csv"})
    if (fs::is_regular_file(dir / name, ec)) return true;
  return false;
}

/// What a run writes: every *.csv, *.h5, *.xmf and *.json at the folder's top level.
bool is_run_output(const fs::path& p) {
  const auto ext = p.extension().string();
  const auto name = p.filename().string();
  const bool checkpoint_tmp = name.starts_with("checkpoint.") && name.ends_with(".h5.tmp");  // every rank's
  const bool rebuild_tmp = name.starts_with("snapshots.") && name.ends_with(".h5.rebuild.tmp");  // a resume stopped rebuilding
  return ext == ".csv" || ext == ".h5" || ext == ".xmf" || ext == ".json" || name == "snapshots.xmf.tmp" || checkpoint_tmp ||
         rebuild_tmp || name == "summary.json.tmp";
}

}  // namespace

OutputFolder::OutputFolder(const std::string& dir, bool overwrite, bool keep_earlier) : dir_(dir) {
  if (dir.empty()) scene_error("--out '': an empty path; give the folder to write the run to (default: out)");
  std::error_code ec;
  const bool exists = fs::exists(dir, ec);
  if (!ec && exists && !fs::is_directory(dir, ec))
    scene_error("--out '{}': exists and is not a folder; give a folder (it is created if missing)", shown(dir));
  if (!ec && !exists) fs::create_directories(dir, ec);
  if (ec)
    scene_error("--out '{}': cannot create the output folder ({}); give a folder that can be created and written", shown(dir),
                ec.message());
  const fs::path probe = fs::path(dir) / ".floe_write_test";
  bool writable = false;
  {
    std::ofstream f(probe);
    writable = static_cast<bool>(f << "x" << std::flush);
  }
  fs::remove(probe, ec);
  if (!writable) scene_error("--out '{}': the folder is not writable; give a folder the run can write to", shown(dir));

  // The lock: flock is released by the kernel however the process ends (kill -9 included), so
  // a lock file nobody holds is a dead run's, never a live one's.
  lock_path_ = (fs::path(dir) / kLockName).string();
  lock_fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    scene_error("--out '{}': cannot create the lock file {} ({}); give a folder the run can write to", shown(dir), kLockName,
                std::strerror(errno));
  char text[64] = {};
  const ssize_t got = ::pread(lock_fd_, text, sizeof(text) - 1, 0);
  const long previous = got > 0 ? std::strtol(text, nullptr, 10) : 0;
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    scene_error("--out '{}': another run (pid {}) is writing to this folder (it holds {}); give another folder, or wait "
                "for that run to end", shown(dir), previous, kLockName);
  }
  if (previous > 0)
    fmt::print(stderr, "floe: note: --out '{}': took over a stale lock of pid {} (no process holds it: that run was killed "
                       "or crashed; its files are as it left them)\n", shown(dir), previous);

  if (!keep_earlier && holds_a_run(dir)) {
    std::vector<fs::path> old;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file(ec) && is_run_output(e.path())) old.push_back(e.path());
    if (!overwrite) {
      std::vector<std::string> names;
      for (std::size_t i = 0; i < old.size() && i < 6; ++i) names.push_back(old[i].filename().string());
      ::close(lock_fd_);  // touch nothing: not even the lock stays
      lock_fd_ = -1;
      if (previous <= 0) fs::remove(lock_path_, ec);
      scene_error("--out '{}': holds an earlier run ({}{}); give another folder, or --overwrite to remove that run's files "
                  "first", shown(dir), fmt::join(names, ", "), old.size() > names.size() ? ", ..." : "");
    }
    for (const auto& p : old) {
      fs::remove(p, ec);
      if (ec)
        scene_error("--out '{}': --overwrite cannot remove {} ({}); remove it by hand or give another folder", shown(dir),
                    p.filename().string(), ec.message());
    }
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    scene_error("--out '{}': cannot write the lock file {} ({}); is the disk full?", shown(dir), kLockName, std::strerror(errno));
}

OutputFolder::~OutputFolder() {
  if (lock_fd_ < 0) return;
  std::error_code ec;
  fs::remove(lock_path_, ec);  // before the unlock: a run that starts now creates a fresh file
  ::close(lock_fd_);
}

}  // namespace engine
