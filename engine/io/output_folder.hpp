// SPDX-License-Identifier: MIT
#pragma once
/// @file The folder a run writes to, held for as long as the run.
///
/// Before step 1 it is created if missing and checked writable; a path that cannot hold the run
/// is an input error naming --out (exit 2). Then the run takes an exclusive lock on it
/// (DIR/.floe.lock: flock(2) plus the pid inside): a second run into a folder that a live run
/// holds stops at once, touching nothing; a lock file that nobody holds (its run was killed) is
/// reported and taken over. A folder that holds an earlier run's files is refused unless
/// `overwrite`, which first removes those files (DIR's *.csv, *.h5, *.xmf, *.json), so nothing of
/// the earlier run is left beside the new one. The lock is released when this object dies.
#include <string>

namespace engine {

class OutputFolder {
 public:
  /// `keep_earlier`: the run continues the files there (floe resume), so they stay.
  OutputFolder(const std::string& dir, bool overwrite, bool keep_earlier = false);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  const std::string& path() const { return dir_; }

  static constexpr const char* kLockName = ".floe.lock";

 private:
  std::string dir_, lock_path_;
  int lock_fd_ = -1;
};

}  // namespace engine
