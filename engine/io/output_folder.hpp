// SPDX-License-Identifier: MIT
#pragma once
/// @file The folder a run writes to, held for as long as the run.
///
/// Before step 1 it is created if missing and checked writable; a path that cannot hold the run
/// is an input error naming --out (exit 2). Then the run takes an exclusive lock on it
/// (DIR/.floe.lock: flock(2) plus the pid inside): a second run into a folder that a live run
/// holds stops at once, touching nothing; a lock file that nobody holds (its run was killed) is
/// reported and taken over. What a run wrote is what its list DIR/.floe.files names
/// (engine/io/output_manifest.hpp): a folder whose list names files that are there holds an
/// earlier run and is refused unless `overwrite`, which removes those files and nothing else. A
/// file with a name a run writes (summary.json, profile_0.10.csv, ...) that no list names is a
/// user's: the folder is refused, with or without `overwrite` (floe never writes over a file it
/// did not write). Nothing is touched before every check has passed. The lock is released, and
/// the list closed, when this object dies.
#include <string>

namespace engine {

class OutputFolder {
 public:
  /// `keep_earlier`: the run continues the files there (floe resume): the folder's list must
  /// carry `run_id` (the checkpoint's), else CheckpointError. A fresh run starts a new list
  /// with `run_id` and `scene`; on several ranks (`ranks` > 1) it lists every rank's files.
  OutputFolder(const std::string& dir, bool overwrite, bool keep_earlier, const std::string& run_id,
               const std::string& scene, int ranks = 1);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  const std::string& path() const { return dir_; }

  static constexpr const char* kLockName = ".floe.lock";

 private:
  [[noreturn]] void refuse(const std::string& message, long previous);  ///< unlocks, touches nothing, throws
  std::string dir_, lock_path_;
  int lock_fd_ = -1;
};

}  // namespace engine
