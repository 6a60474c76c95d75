// SPDX-License-Identifier: MIT
#include "tools/floe/report.hpp"

#include "engine/core/print.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#ifndef FLOE_PYTHON_DIR
#define FLOE_PYTHON_DIR ""
#endif

namespace floe_cli {

namespace fs = std::filesystem;

namespace {

/// The folder that holds floe_results: $FLOE_PYTHON_PATH, else the source tree's python/ this
/// floe was built from.
std::string package_dir() {
  if (const char* env = std::getenv("FLOE_PYTHON_PATH"); env && *env) return env;
  return FLOE_PYTHON_DIR;
}

/// $FLOE_PYTHON, else Debian's /usr/bin/python3 (the one tools/install_deps.sh gives numpy,
/// pandas, matplotlib and h5py), else the first python3 on PATH.
std::string python() {
  if (const char* env = std::getenv("FLOE_PYTHON"); env && *env) return env;
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

}  // namespace

int run_report(const ReportOptions& opt) {
  const std::string pkg = package_dir();
  std::error_code ec;
  if (pkg.empty() || !fs::exists(fs::path(pkg) / "floe_results" / "report.py", ec)) {
    engine::print_stderr("floe: environment error: floe report needs the Python package floe_results, not found in '{}' "
                         "(set FLOE_PYTHON_PATH to the python/ folder of floe's sources)\n", pkg);
    return 2;
  }
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = pkg + (old && *old ? std::string(":") + old : std::string());
  ::setenv("PYTHONPATH", path.c_str(), 1);
  const std::string py = python(), frames = std::to_string(opt.frames);
  std::vector<const char*> args = {py.c_str(), "-m", "floe_results.report", opt.dir.c_str(), "--frames", frames.c_str(),
                                   nullptr};
  ::execvp(py.c_str(), const_cast<char* const*>(args.data()));
  engine::print_stderr("floe: environment error: floe report cannot start '{}': {} (apt-get install python3 "
                       "python3-pandas python3-matplotlib python3-h5py, or set FLOE_PYTHON)\n", py, std::strerror(errno));
  return 2;
}

}  // namespace floe_cli
