// SPDX-License-Identifier: MIT
#pragma once
/// @file Helpers for tests: load scenes, step them, run the floe binary.
#include "engine/run/simulation.hpp"

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace floe_test {

/// The registry with every built-in system.
const engine::SystemRegistry& registry();

/// Slot of a registered body load in Body::loads, and the two built-in loads of a body: the
/// fluid's (couple/pressure_force) and the contacts' (dem/contact_force).
std::size_t load_slot(std::string_view name);
inline const engine::BodyLoad& hydro(const engine::Body& b) { return b.loads.at(load_slot("hydro")); }
inline const engine::BodyLoad& contact(const engine::Body& b) { return b.loads.at(load_slot("contact")); }
inline engine::BodyLoad& contact(engine::Body& b) { return b.loads.at(load_slot("contact")); }

/// Loads scenes/<name> from the source tree with overrides.
std::unique_ptr<engine::Simulation> load_scene(const std::string& name, const std::vector<std::string>& overrides = {});
/// Loads a scene from text.
std::unique_ptr<engine::Simulation> load_text(const std::string& text, const std::vector<std::string>& overrides = {});

/// Result of running the floe executable.
struct Command {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};
/// Runs `floe ARGS` (ARGS is pasted into a shell command line).
Command run_floe(const std::string& args);
/// Writes `text` to a fresh file in a temporary directory and returns its path.
std::string write_temp(const std::string& filename, const std::string& text);
/// An empty folder `name` in the temporary directory (emptied if it exists).
std::string fresh_dir(const std::string& name);
/// A file's whole contents, bytes as they are ("" if it cannot be read).
std::string read_file(const std::string& path);
/// Runs a shell command line (not only floe) and returns its stdout and stderr.
std::string shell(const std::string& cmd);

/// The "observables" object of a run's summary.json (name -> value; `null` reads NaN).
std::map<std::string, double> summary_observables(const std::string& run_dir);
/// Reads a CSV with '#' comment lines; returns the columns named in `columns`.
std::vector<std::vector<double>> read_columns(const std::string& path, const std::vector<std::string>& columns);

}  // namespace floe_test

namespace floe_test {

/// Observables recorded every `every` seconds while stepping a scene to its end_time.
struct Series {
  std::vector<double> t;
  std::map<std::string, std::vector<double>> values;
};
Series run_and_observe(engine::Simulation& sim, double every);

}  // namespace floe_test
