// SPDX-License-Identifier: MIT
#pragma once
/// @file `floe report DIR`: one self-contained page, DIR/report.html, for any run or ensemble
/// folder. The page is drawn by the Python package of the repository (python/floe_results,
/// report.py) with Debian's python3 (numpy, pandas, matplotlib, h5py); this command finds both
/// and hands over to it, so its exit code is the report's: 0 written, 2 the folder holds no run
/// (named), or python3 or the package is missing (named, with what to install or set).
#include <string>

namespace floe_cli {

struct ReportOptions {
  std::string dir;
  int frames = 4;  ///< particle frames on the page (0: none)
};

/// Replaces the process with the report's Python; returns 2 only when that cannot start.
int run_report(const ReportOptions& opt);

}  // namespace floe_cli
