// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "engine/run/run_files.hpp"

#include "engine/io/write_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace engine {

RunFiles::RunFiles(std::string dir, const OutputSpec& spec, double checkpoint_every, bool write, const Communicator& comm)
    : dir_(std::move(dir)), spec_(spec), checkpoint_every_(checkpoint_every), write_(write && comm.rank() == 0),
      snapshots_on_(write && spec.snapshots), checkpoints_on_(write), diagnostics_on_(write), comm_(&comm), eps_(1e-9 * spec.every),
      next_output_(spec.every), next_snapshot_(spec.snapshot_every) {
  if (checkpoint_every_ > 0) next_checkpoint_ = checkpoint_every_;
}

void RunFiles::start(const ParticleStore& store, const BodyStore& bodies, const Clock& clock) {
  if (snapshots_on_) {
    snapshots_ = std::make_unique<SnapshotWriter>(dir_, *comm_);
    snapshots_->write(store, clock.time, clock.step);
  }
  if (!write_) return;
  if (bodies.any(BodyMotion::Free)) {
    bodies_ = std::make_unique<BodyWriter>(dir_, bodies);
    bodies_->write(bodies, clock.time);
  }
}

void RunFiles::save(StateSection& out) const {
  out.put("next_output", next_output_), out.put("next_snapshot", next_snapshot_);
  out.put("diag_open", static_cast<std::uint8_t>(diagnostics_csv_.is_open())), out.put("diag_bytes", diagnostics_csv_.bytes());
  out.put("diag_digest", diagnostics_csv_.digest());
  out.put_strings("diag_columns", diagnostics_columns_);
  out.put("obs_open", static_cast<std::uint8_t>(observables_csv_.is_open())), out.put("obs_bytes", observables_csv_.bytes());
  out.put("obs_digest", observables_csv_.digest());
  {
    std::vector<std::string> files;
    std::vector<long> bytes;
    std::vector<std::uint64_t> digests;
    for (const auto& [file, w] : series_csv_) files.push_back(file), bytes.push_back(w.bytes()), digests.push_back(w.digest());
    out.put_strings("series_files", files);
    for (std::size_t i = 0; i < files.size(); ++i)
      out.put(fmt::format("series_bytes_{}", i), bytes[i]), out.put(fmt::format("series_digest_{}", i), digests[i]);
  }
  out.put("snapshots_open", static_cast<std::uint8_t>(snapshots_ != nullptr));
  if (snapshots_) {
    auto section = out.sub("snapshots");
    snapshots_->save(section);
  }
  out.put("bodies_open", static_cast<std::uint8_t>(bodies_ != nullptr));
  if (bodies_) {
    auto section = out.sub("bodies");
    bodies_->save(section);
  }
}

void RunFiles::resume(const StateSection& at, const Clock& clock) {
  next_output_ = at.get<double>("next_output");
  next_snapshot_ = at.get<double>("next_snapshot");
  while (next_checkpoint_ <= clock.time + eps_) next_checkpoint_ += checkpoint_every_;
  // Every table is proved to hold what the run wrote before any file is cut or continued.
  if (write_) {
    if (at.get<std::uint8_t>("diag_open"))
      verify_prefix(dir_ + "/diagnostics.csv", at.get<long>("diag_bytes"), at.get<std::uint64_t>("diag_digest"));
    if (at.get<std::uint8_t>("obs_open"))
      verify_prefix(dir_ + "/observables.csv", at.get<long>("obs_bytes"), at.get<std::uint64_t>("obs_digest"));
    if (at.get<std::uint8_t>("bodies_open")) BodyWriter::verify(dir_, at.sub("bodies"));
    if (at.has("series_files")) {
      const auto files = at.get_strings("series_files");
      for (std::size_t i = 0; i < files.size(); ++i)
        verify_prefix(dir_ + "/" + files[i], at.get<long>(fmt::format("series_bytes_{}", i)),
                      at.get<std::uint64_t>(fmt::format("series_digest_{}", i)));
    }
  }
  if (snapshots_on_ && at.get<std::uint8_t>("snapshots_open"))  // every rank its own file
    snapshots_ = std::make_unique<SnapshotWriter>(dir_, at.sub("snapshots"), *comm_);
  if (!write_) return;
  if (at.get<std::uint8_t>("diag_open")) {
    diagnostics_csv_ = CsvWriter::resume(dir_ + "/diagnostics.csv", at.get<long>("diag_bytes"),
                                          at.get<std::uint64_t>("diag_digest"));
    diagnostics_columns_ = at.get_strings("diag_columns");
    columns_fixed_ = true;
  }
  if (at.get<std::uint8_t>("obs_open"))
    observables_csv_ = CsvWriter::resume(dir_ + "/observables.csv", at.get<long>("obs_bytes"),
                                          at.get<std::uint64_t>("obs_digest"));
  if (at.get<std::uint8_t>("bodies_open")) bodies_ = std::make_unique<BodyWriter>(dir_, at.sub("bodies"));
  if (at.has("series_files")) {
    const auto files = at.get_strings("series_files");
    for (std::size_t i = 0; i < files.size(); ++i)
      series_csv_.emplace_back(files[i], CsvWriter::resume(dir_ + "/" + files[i], at.get<long>(fmt::format("series_bytes_{}", i)),
                                                           at.get<std::uint64_t>(fmt::format("series_digest_{}", i))));
  }
}

void RunFiles::write_series(ObservedSeries& series) {
  for (auto& s : series.series) {
    if (write_ && !s.pending.empty()) {
      CsvWriter* w = nullptr;
      for (auto& [file, writer] : series_csv_)
        if (file == s.file) w = &writer;
      if (!w) w = &series_csv_.emplace_back(s.file, CsvWriter(dir_ + "/" + s.file, s.columns)).second;
      for (const auto& r : s.pending) w->row(r);
    }
    s.pending.clear();
  }
}

void RunFiles::after_step(const Clock& clock, const Diagnostics& diagnostics) {
  if (!diagnostics_on_ || (clock.step % spec_.diagnostics_every != 0 && clock.step != 1)) return;
  // The columns are fixed by the first row (rank 0's, or the checkpoint's); on several ranks
  // every rank takes rank 0's list once, since the ranks' systems may report in other orders.
  if (!columns_fixed_) {
    for (const auto& [n, v] : diagnostics.values()) diagnostics_columns_.push_back(n);
    columns_fixed_ = true;
  }
  if (comm_->ranks() > 1 && !columns_shared_) {
    std::string mine;
    for (const auto& n : diagnostics_columns_) mine += n + "\n";
    const auto all = gather_texts(*comm_, comm_->rank() == 0 ? std::optional(mine) : std::nullopt);
    diagnostics_columns_.clear();
    for (std::size_t at = 0, end; (end = all[0]->find('\n', at)) != std::string::npos; at = end + 1)
      diagnostics_columns_.push_back(all[0]->substr(at, end - at));
    columns_shared_ = true;
  }
  const std::vector<double> values = diagnostics.over_ranks(diagnostics_columns_, *comm_);
  if (!write_) return;
  if (!diagnostics_csv_.is_open()) {
    std::vector<std::string> header{"step", "t", "dt"};
    header.insert(header.end(), diagnostics_columns_.begin(), diagnostics_columns_.end());
    diagnostics_csv_ = CsvWriter(dir_ + "/diagnostics.csv", header);
  }
  // A diagnostic a system first reports after the first row cannot get a column (the file is
  // already written): say so once, keep rows aligned.
  std::vector<double> row{static_cast<double>(clock.step), clock.time, clock.dt};
  row.insert(row.end(), values.begin(), values.end());
  if (diagnostics.values().size() > diagnostics_columns_.size() && !diagnostics_warned_) {
    diagnostics_warned_ = true;
    for (const auto& [n, v] : diagnostics.values())
      if (std::find(diagnostics_columns_.begin(), diagnostics_columns_.end(), n) == diagnostics_columns_.end())
        engine::print_stderr("floe: diagnostic '{}' was first reported at step {}, after diagnostics.csv's header: "
                           "it is not in the file (its system should report it from step 1)\n", n, clock.step);
  }
  diagnostics_csv_.row(row);
}

bool RunFiles::output_due(const Clock& clock) const { return clock.time >= next_output_ - eps_ || at_end(clock); }

void RunFiles::write_outputs(const Clock& clock, const Observables& obs, ObservedTables& tables, const BodyStore& bodies) {
  if (write_ && !obs.values.empty()) {
    if (!observables_csv_.is_open()) {
      std::vector<std::string> header{"t"};
      for (const auto& [n, v] : obs.values) header.push_back(n);
      observables_csv_ = CsvWriter(dir_ + "/observables.csv", header);
    }
    std::vector<double> row{clock.time};
    for (const auto& [n, v] : obs.values) row.push_back(v);
    observables_csv_.row(row);
  }
  if (write_)
    for (const auto& tab : tables.pending) {
      CsvWriter w(dir_ + "/" + tab.file, tab.columns);
      for (const auto& r : tab.rows) w.row(r);
      w.close();
    }
  tables.pending.clear();
  if (bodies_) bodies_->write(bodies, clock.time);
  while (next_output_ <= clock.time + eps_) next_output_ += spec_.every;
}

void RunFiles::snapshot_if_due(const ParticleStore& store, const Clock& clock) {
  if (!snapshots_ || !(clock.time >= next_snapshot_ - eps_ || at_end(clock))) return;
  snapshots_->write(store, clock.time, clock.step);
  while (next_snapshot_ <= clock.time + eps_) next_snapshot_ += spec_.snapshot_every;
}

bool RunFiles::checkpoint_due(const Clock& clock) const {
  return checkpoints_on_ && clock.time >= next_checkpoint_ - eps_ && !at_end(clock);
}

void RunFiles::checkpoint_written(const Clock& clock) {
  while (next_checkpoint_ <= clock.time + eps_) next_checkpoint_ += checkpoint_every_;
}

void RunFiles::post_mortem_snapshot(const ParticleStore& store, const Clock& clock) {
  // Not on several ranks: a snapshot there is collective, and a failed rank ends the run alone.
  if (snapshots_ && comm_->ranks() == 1) snapshots_->write(store, clock.time, clock.step);
}

void RunFiles::close() {
  if (snapshots_) snapshots_->close();
  if (bodies_) bodies_->close();
  diagnostics_csv_.close();
  observables_csv_.close();
  for (auto& [file, w] : series_csv_) w.close();
}

}  // namespace engine
