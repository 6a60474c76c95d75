// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "engine/io/output_folder.hpp"

#include "engine/core/error.hpp"
#include "engine/io/output_manifest.hpp"
#include "engine/store/state.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

namespace engine {

namespace fs = std::filesystem;

namespace {

std::string shown(const std::string& dir) {
  return dir.size() > 120 ? fmt::format("{}... ({} characters)", dir.substr(0, 100), dir.size()) : dir;
}

/// The regular files in `dir` with a name a run writes that `listed` does not name.
std::vector<std::string> unlisted_run_names(const fs::path& dir, const std::set<std::string>& listed) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && is_floe_output_name(name) && !listed.count(name)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string some(const std::vector<std::string>& names) {
  std::vector<std::string> first(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(names.size(), 6)));
  return fmt::format("{}{}", fmt::join(first, ", "), names.size() > first.size() ? fmt::format(", ... ({} in all)", names.size()) : "");
}

}  // namespace

void OutputFolder::refuse(const std::string& message, long previous) {
  std::error_code ec;
  ::close(lock_fd_);  // touch nothing: not even the lock stays
  lock_fd_ = -1;
  if (previous <= 0) fs::remove(lock_path_, ec);
  throw SceneError(message);
}

OutputFolder::OutputFolder(const std::string& dir, bool overwrite, bool keep_earlier, const std::string& run_id,
                           const std::string& scene, int ranks)
    : dir_(dir) {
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
    engine::print_stderr("floe: note: --out '{}': took over a stale lock of pid {} (no process holds it: that run was killed "
                       "or crashed; its files are as it left them)\n", shown(dir), previous);

  OutputManifest listed;
  bool has_list = false;
  try {
    has_list = OutputManifest::read(dir, listed);
  } catch (const SceneError& e) {
    refuse(fmt::format("--out '{}': {}", shown(dir), e.what()), previous);
  }
  const std::set<std::string> listed_names(listed.files.begin(), listed.files.end());
  if (const auto users = unlisted_run_names(dir, listed_names); !users.empty())
    refuse(fmt::format("--out '{}': holds {} with the name(s) a run writes that no run of floe listed in {} ({}): floe never "
                       "writes over or removes a file it did not write; move them away, or give another folder",
                       shown(dir), users.size() == 1 ? "a file" : "files", OutputManifest::kFileName, some(users)),
           previous);
  if (keep_earlier) {
    if (!has_list)
      refuse(fmt::format("--out '{}': holds no {} (the list of its run's files): it is not the folder of a run this floe "
                         "wrote, and a resume continues only its own run's files", shown(dir), OutputManifest::kFileName),
             previous);
    if (listed.run_id != run_id) {
      ::close(lock_fd_);
      lock_fd_ = -1;
      if (previous <= 0) fs::remove(lock_path_, ec);
      throw CheckpointError(fmt::format("the checkpoint belongs to run {} (scene '{}'); the folder '{}' holds run {} (scene '{}'): a "
                                        "checkpoint resumes only the folder of the run that wrote it",
                                        run_id, scene, shown(dir), listed.run_id, listed.scene));
    }
  } else {
    std::vector<std::string> earlier;
    for (const auto& name : listed.files)
      if (fs::is_regular_file(fs::path(dir) / name, ec)) earlier.push_back(name);
    if (!earlier.empty() && !overwrite)
      refuse(fmt::format("--out '{}': holds an earlier run ({}); give another folder, or --overwrite to remove that run's "
                         "files first (only those {} lists)", shown(dir), some(earlier), OutputManifest::kFileName),
             previous);
    for (const auto& name : earlier) {
      fs::remove(fs::path(dir) / name, ec);
      if (ec)
        scene_error("--out '{}': --overwrite cannot remove {} ({}); remove it by hand or give another folder", shown(dir), name,
                    ec.message());
    }
  }
  open_output_manifest(dir, run_id, scene, !keep_earlier);
  if (!keep_earlier && ranks > 1)  // the other ranks' files, which their processes cannot list
    for (int r = 0; r < ranks; ++r)
      for (const char* pattern : {"snapshots.rank{:03d}.h5", "checkpoint.rank{:03d}.h5", "checkpoint.rank{:03d}.h5.tmp",
                                  "checkpoint.rank{:03d}.prev.h5", "checkpoint.rank{:03d}.prev.h5.tmp",
                                  "snapshots.rank{:03d}.h5.rebuild.tmp"})
        record_output((fs::path(dir) / fmt::format(fmt::runtime(pattern), r)).string());
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    scene_error("--out '{}': cannot write the lock file {} ({}); is the disk full?", shown(dir), kLockName, std::strerror(errno));
}

OutputFolder::~OutputFolder() {
  if (lock_fd_ < 0) return;
  close_output_manifest();
  std::error_code ec;
  fs::remove(lock_path_, ec);  // before the unlock: a run that starts now creates a fresh file
  ::close(lock_fd_);
}

}  // namespace engine
