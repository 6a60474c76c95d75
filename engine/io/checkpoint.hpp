// SPDX-License-Identifier: MIT
#pragma once
/// @file Checkpoint files: a run's whole state (engine/store/state.hpp) in one HDF5 file.
///
/// DIR/checkpoint.h5 holds one uint8 dataset per archive entry, named by its key
/// ("columns/position", "resources/bodies/com", ...), the list of keys (`keys`), and on the
/// root group the attributes `format`, `floe_version` and `checksum` (FNV-1a over every key and
/// byte). It is written beside its place (checkpoint.h5.tmp), synced to disk, and renamed over
/// it; the one before is kept as checkpoint.prev.h5. A kill at any moment leaves at least one
/// whole checkpoint: the newest of the two is used by `floe resume`.
#include "engine/store/state.hpp"

#include <string>

namespace engine {

inline constexpr int kCheckpointFormat = 1;
const char* floe_version();

/// Writes `archive` to DIR/<name> atomically (the earlier DIR/<name> becomes DIR/checkpoint.prev.h5
/// when `keep_previous`). Throws WriteError naming the file and the OS error.
void write_checkpoint(const std::string& dir, const StateArchive& archive, const std::string& name = "checkpoint.h5",
                      bool keep_previous = true);
/// Reads a checkpoint file; throws CheckpointError naming what is wrong (not a checkpoint,
/// another format or floe version, a damaged entry or checksum).
StateArchive read_checkpoint(const std::string& file);
/// The checkpoint `floe resume DIR` continues from: DIR/checkpoint.h5, else DIR/checkpoint.prev.h5
/// (a kill between the two renames of a write); throws CheckpointError if DIR has neither.
std::string newest_checkpoint(const std::string& dir);

}  // namespace engine
