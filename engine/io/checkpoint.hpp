// SPDX-License-Identifier: MIT
#pragma once
/// @file Checkpoint files: a run's whole state (engine/store/state.hpp) in one HDF5 file.
///
/// DIR/checkpoint.h5 holds one uint8 dataset per archive entry, named by its key
/// ("columns/position", "resources/bodies/com", ...), the list of keys (`keys`), and on the
/// root group the attributes `format`, `floe_version` and `checksum` (engine/io/word_digest.hpp
/// over every key and byte). Its first 512 bytes (HDF5's user block, which HDF5 skips: h5py opens the file as it
/// is) hold floe's header, printable lines "floe checkpoint", "format", "floe_version",
/// "bytes" and "digest" (WordDigest of everything after the header): a resume proves the file
/// whole with it before HDF5 reads it. The file is built in memory and written by floe (a full
/// disk fails floe's checked write, not HDF5's). It is written beside its place (checkpoint.h5.tmp), synced to disk, and renamed over
/// it; the one before is kept as checkpoint.prev.h5. A kill at any moment leaves at least one
/// whole checkpoint: the newest of the two is used by `floe resume`.
///
/// A run on several ranks writes one file per rank, DIR/checkpoint.rank<r>.h5 (rank r's own
/// particles and ghosts, its decomposition and its systems' state; kept before as
/// checkpoint.rank<r>.prev.h5), in two phases: every rank writes and syncs its .tmp, the ranks
/// agree that all of them succeeded, then each renames its own. A kill inside the renames leaves
/// some ranks one checkpoint ahead; `floe resume` then takes the older one on those ranks (their
/// .prev), so every rank continues from the same step.
#include "engine/store/state.hpp"

#include <string>

namespace engine {

/// 3: the digests are WordDigest (format 2 had byte-wise FNV-1a, ~20x slower on a 2 mm state).
inline constexpr int kCheckpointFormat = 3;
const char* floe_version();

/// The file names of rank `rank`'s checkpoint in a run on `ranks` ranks: checkpoint.h5 and
/// checkpoint.prev.h5 on one process, checkpoint.rank<r>.h5 and checkpoint.rank<r>.prev.h5
/// (r with three digits, as the snapshot files) on several.
struct CheckpointNames {
  std::string current, previous;
};
CheckpointNames checkpoint_names(int rank, int ranks);

/// Writes `archive` to DIR/<name> atomically (the earlier DIR/<name> becomes its .prev.h5, e.g.
/// DIR/checkpoint.prev.h5, when `keep_previous`). Throws WriteError naming the file and the OS error.
void write_checkpoint(const std::string& dir, const StateArchive& archive, const std::string& name = "checkpoint.h5",
                      bool keep_previous = true);
/// The two phases of write_checkpoint, for a checkpoint written by several ranks together:
/// stage_checkpoint writes and syncs DIR/<name>.tmp; commit_checkpoint renames it over DIR/<name>
/// (keeping the earlier one as its .prev.h5 when `keep_previous`); discard_checkpoint removes the
/// .tmp (another rank's write failed).
void stage_checkpoint(const std::string& dir, const StateArchive& archive, const std::string& name);
void commit_checkpoint(const std::string& dir, const std::string& name, bool keep_previous);
void discard_checkpoint(const std::string& dir, const std::string& name);
/// Reads a checkpoint file; throws CheckpointError naming what is wrong (not a checkpoint,
/// another format or floe version, a damaged entry or checksum).
StateArchive read_checkpoint(const std::string& file);
/// Proves a checkpoint file whole by floe's header alone (format, version, length, digest),
/// reading no HDF5; throws CheckpointError naming what is wrong.
void verify_checkpoint_file(const std::string& file);
/// The checkpoint `floe resume DIR` continues from: DIR/checkpoint.h5, else DIR/checkpoint.prev.h5
/// (a kill between the two renames of a write); throws CheckpointError if DIR has neither.
std::string newest_checkpoint(const std::string& dir);
/// The number of ranks of the run whose checkpoint DIR holds as checkpoint.rank000.h5 (or its
/// .prev): 0 if it holds none (a run on one process writes checkpoint.h5).
int checkpoint_ranks(const std::string& dir);

}  // namespace engine
