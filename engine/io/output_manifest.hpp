// SPDX-License-Identifier: MIT
#pragma once
/// @file DIR/.floe.files: the list of what a run wrote into its folder, so that floe only ever
/// removes or continues its own files, never a user's.
///
/// A fresh run starts the list with its run id (a random 64-bit number, also kept in every
/// checkpoint as meta/run_id) and its scene's name; every writer records a file's name here
/// *before* creating it (record_output), so a run killed at any moment has listed all it
/// wrote. `--overwrite` removes the listed files and nothing else; `floe resume` continues a
/// folder only if its list carries the checkpoint's run id. The names are plain file names in
/// the folder (no '/'); a line that is not `run`, `scene` or `file` is refused as damage.
#include <cstdint>
#include <string>
#include <vector>

namespace engine {

struct OutputManifest {
  static constexpr const char* kFileName = ".floe.files";
  std::string run_id;               ///< 16 hex digits
  std::string scene;                ///< the scene's name
  std::vector<std::string> files;   ///< in the order they were recorded

  /// Reads DIR/.floe.files; false if there is none. Throws SceneError naming the line if it is damaged.
  static bool read(const std::string& dir, OutputManifest& out);
  /// A fresh random run id (16 hex digits).
  static std::string new_run_id();
};

/// Makes DIR/.floe.files the list this process records to: `fresh` starts it anew (run id,
/// scene), otherwise the names already listed are kept and new ones appended. One folder per
/// process at a time; close_output_manifest() ends it.
void open_output_manifest(const std::string& dir, const std::string& run_id, const std::string& scene, bool fresh);
void close_output_manifest();
/// Records the file at `path` in the open list when `path` lies in its folder (once per
/// name; a no-op when no list is open, as in tests and on ranks other than 0). Throws
/// WriteError when the list cannot be written: a file floe cannot list, it does not create.
void record_output(const std::string& path);
/// Whether `name` (a plain file name) is one that a run of floe writes at its folder's top
/// level: what --overwrite would take for a run's file and a run would write over.
bool is_floe_output_name(const std::string& name);

}  // namespace engine
