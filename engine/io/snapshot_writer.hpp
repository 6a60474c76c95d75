// SPDX-License-Identifier: MIT
#pragma once
/// @file HDF5 snapshots plus an XDMF index that ParaView opens as a time series.
///
/// One HDF5 file holds one group per snapshot (`/snapshot_000012`, attributes `time`, `step` and
/// `kind_names`, the kind numbers' names in order, `;`-separated), with a
/// dataset per output column (position, velocity, pressure, kind, body, free-surface flag, ...).
/// The file is flushed after every snapshot and the XDMF file is rewritten whole, so a killed run
/// leaves readable data. Open `snapshots.xmf` in ParaView ("Xdmf3 Reader S" or "XDMF Reader").
///
/// On several ranks each rank writes its owned particles to its own file,
/// `snapshots.rank<r>.h5` (same groups and datasets), and rank 0 writes the one index: each
/// time a spatial collection of the ranks' pieces, so ParaView opens the run as one series.
#include "engine/parallel/communicator.hpp"
#include "engine/store/particle_store.hpp"
#include "engine/store/state.hpp"

#include <hdf5.h>

#include <string>
#include <vector>

namespace engine {

class SnapshotWriter {
 public:
  /// Creates DIR/snapshots.h5 and DIR/snapshots.xmf (on several ranks DIR/snapshots.rank<r>.h5
  /// on every rank, the index on rank 0; write() is then collective).
  explicit SnapshotWriter(const std::string& dir, const Communicator& comm = serial_communicator());
  /// Continues DIR/snapshots.h5 (on several ranks this rank's snapshots.rank<r>.h5) from the
  /// point a checkpoint recorded (save()): snapshots written after it are removed (they will be
  /// written again); when one of those was left half-written by a kill (HDF5 cannot unlink it),
  /// the file is rebuilt from the snapshots the checkpoint lists. Throws CheckpointError if the
  /// file is missing or one of the snapshots the checkpoint lists is missing or damaged.
  SnapshotWriter(const std::string& dir, const StateSection& at, const Communicator& comm = serial_communicator());
  ~SnapshotWriter();
  void save(StateSection& out) const;
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  void write(const ParticleStore& store, double time, long step);
  void close();  ///< closes and checks (a full disk can make the close fail)
  std::size_t count() const { return frames_.size(); }

 private:
  struct Field {
    std::string name;
    ColumnType type;
  };
  struct Frame {
    std::string group;
    double time;
    std::size_t n;
    std::vector<Field> fields;  ///< what this snapshot holds (columns may appear later in a run)
    std::vector<std::size_t> per_rank = {};  ///< on several ranks: each rank's particles in it
  };
  void write_xdmf() const;
  // Resuming: the root group's links no frame of the checkpoint names (one empty name when the
  // links cannot be read), unlinking them in place (false when one cannot be), or copying the
  // frames the checkpoint lists into a new file that replaces this one.
  std::vector<std::string> groups_after_the_checkpoint() const;
  bool remove_in_place(const std::vector<std::string>& later);
  void rebuild_from_listed_frames();
  std::string h5_name(int rank) const;
  const Communicator* comm_ = &serial_communicator();
  std::vector<std::byte> buffer_;  ///< owned rows of one column (several ranks)
  std::string dir_, h5_name_, path_;
  hid_t file_ = -1;
  std::vector<Frame> frames_;
};

}  // namespace engine
