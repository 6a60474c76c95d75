// SPDX-License-Identifier: MIT
#pragma once
/// @file What ran and where: the commit floe was built from and the machine it runs on, for
/// summary.json (and so for `floe report` and anyone comparing two runs' timings).
#include <string>

namespace engine {

/// `git describe --always --dirty` of the source tree at build time ("unknown" when it was not
/// a git checkout); a "-dirty" suffix says the build had uncommitted changes.
const char* build_commit();

struct MachineDescription {
  std::string host;          ///< gethostname()
  std::string cpu;           ///< /proc/cpuinfo's first "model name" ("" where there is none)
  unsigned logical_cores = 0;  ///< std::thread::hardware_concurrency()
  double memory_bytes = 0;   ///< /proc/meminfo's MemTotal (0 where unreadable)
  std::string os;            ///< uname: sysname release machine
};

/// The machine this process runs on (read once; nothing here can fail a run).
MachineDescription describe_machine();

}  // namespace engine
