// SPDX-License-Identifier: MIT
#include "engine/core/provenance.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <fstream>
#include <thread>

namespace engine {

namespace {

/// The value after "key" and its colon on the first line of `path` that starts with `key`.
std::string first_field(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, key.size(), key) == 0) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) return "";
      const auto start = line.find_first_not_of(" \t", colon + 1);
      return start == std::string::npos ? "" : line.substr(start);
    }
  return "";
}

}  // namespace

MachineDescription describe_machine() {
  MachineDescription m;
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) == 0) m.host = host;
  m.cpu = first_field("/proc/cpuinfo", "model name");
  m.logical_cores = std::thread::hardware_concurrency();
  const std::string total = first_field("/proc/meminfo", "MemTotal");  // "24553660 kB"
  try {
    if (!total.empty()) m.memory_bytes = 1024.0 * std::stod(total);
  } catch (const std::exception&) {
    m.memory_bytes = 0;
  }
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  return m;
}

}  // namespace engine
