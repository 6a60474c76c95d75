// SPDX-License-Identifier: MIT
#pragma once
/// @file The files of one run and when each is written (Simulation::run's output schedule).
///
///   diagnostics.csv   every `[output] diagnostics_every` steps and at step 1
///   observables.csv   at every output time (`every`) and at the end, with bodies.csv/.h5 and
///   profile_<t>.csv   the observers' tables of that moment
///   <series>.csv      every step a system puts a row in an ObservedSeries (structures.csv)
///   snapshots.h5      every `snapshot_every` and at the end
///   checkpoint.h5     every `checkpoint_every` (the caller writes it: it holds the whole run;
///                     on several ranks each rank writes checkpoint.rank<r>.h5)
/// Times are met with a tolerance of a billionth of the output interval (the clock and the
/// output times are sums of different steps); it does not depend on end_time, so a run resumed
/// with another end time meets every output at the same step. save()/resume() carry the
/// schedule and the files' lengths across a checkpoint: rows written after it are cut off and
/// written again, so none is lost or repeated.
#include "engine/io/body_writer.hpp"
#include "engine/io/csv_writer.hpp"
#include "engine/io/snapshot_writer.hpp"
#include "engine/scene/scene.hpp"
#include "engine/store/resources.hpp"
#include "engine/store/state.hpp"
#include "engine/system/system.hpp"

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace engine {

class RunFiles {
 public:
  /// `write` false: the schedule runs, no file is written (tests, benchmarks). On several ranks
  /// (`comm`) rank 0 writes the tables and each rank its own snapshot file (SnapshotWriter).
  RunFiles(std::string dir, const OutputSpec& spec, double checkpoint_every, bool write,
           const Communicator& comm = serial_communicator());

  /// A fresh run: opens the series and writes their first frame (t = 0).
  void start(const ParticleStore& store, const BodyStore& bodies, const Clock& clock);
  /// A resumed run: continues the files from the point `at` recorded (see save()).
  void resume(const StateSection& at, const Clock& clock);
  /// Records where the files and the schedule stand, for a checkpoint.
  void save(StateSection& out) const;

  /// After each step: the diagnostics row, when due.
  void after_step(const Clock& clock, const Diagnostics& diagnostics);
  /// After each step: the rows the systems put in their series (ObservedSeries), which are then emptied.
  void write_series(ObservedSeries& series);
  /// Whether the observers run after this step (an output time, or the end).
  bool output_due(const Clock& clock) const;
  /// Writes what the observers produced at an output time and advances the schedule.
  void write_outputs(const Clock& clock, const Observables& obs, ObservedTables& tables, const BodyStore& bodies);
  /// A snapshot, when one is due.
  void snapshot_if_due(const ParticleStore& store, const Clock& clock);
  /// Whether a periodic checkpoint is due after this step (never at the end: the caller writes
  /// the last one); checkpoint_written() advances the schedule.
  bool checkpoint_due(const Clock& clock) const;
  void checkpoint_written(const Clock& clock);
  /// A snapshot of the state a failed or stopped run ended in.
  void post_mortem_snapshot(const ParticleStore& store, const Clock& clock);
  /// Closes every file and checks the closes (a full disk can fail one).
  void close();

  bool writes() const { return write_; }
  double checkpoint_every() const { return checkpoint_every_; }

 private:
  bool at_end(const Clock& clock) const { return clock.time >= clock.end_time - eps_; }
  std::string dir_;
  OutputSpec spec_;
  double checkpoint_every_ = 0.0;
  bool write_ = true;      ///< the tables (rank 0)
  bool snapshots_on_ = true;  ///< the snapshot series (every rank)
  bool checkpoints_on_ = true;  ///< the checkpoints (every rank its own file)
  bool diagnostics_on_ = true;  ///< the diagnostics rows: combined over the ranks, written by rank 0
  const Communicator* comm_;
  double eps_ = 0.0;
  double next_output_ = 0.0, next_snapshot_ = 0.0, next_checkpoint_ = std::numeric_limits<double>::infinity();
  CsvWriter diagnostics_csv_, observables_csv_;
  std::vector<std::pair<std::string, CsvWriter>> series_csv_;  ///< per ObservedSeries file, opened at its first row
  std::vector<std::string> diagnostics_columns_;  ///< fixed by the first row (on ranks, by rank 0's)
  bool columns_fixed_ = false;                    ///< by the first row, or by the checkpoint
  bool columns_shared_ = false;                   ///< on ranks: every rank has rank 0's columns
  bool diagnostics_warned_ = false;
  std::unique_ptr<SnapshotWriter> snapshots_;
  std::unique_ptr<BodyWriter> bodies_;
};

}  // namespace engine
