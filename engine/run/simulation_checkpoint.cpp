// SPDX-License-Identifier: MIT
// Simulation's checkpoints: capture() and restore() of the whole state, the layout of a rank's
// own share, and resume() of a run folder on one process or on ranks (engine/io/README.md).
#include "engine/run/simulation.hpp"

#include "engine/core/print.hpp"
#include "engine/core/threads.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/output_manifest.hpp"
#include "engine/run/run_files.hpp"
#include "engine/store/core_components.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace engine {

namespace fs = std::filesystem;

StateArchive Simulation::capture() const {
  StateArchive a;
  StateSection meta(a, "meta/");
  meta.put_string("scene_text", scene_text_);
  meta.put_string("scene_file", cfg_->file());
  meta.put_string("scene_name", desc_.info.name);
  meta.put_string("run_id", run_id_);  // the folder's .floe.files carries the same: a resume proves it
  meta.put_strings("overrides", overrides_);
  std::vector<std::string> attached_names, attached_texts;
  for (const auto& [name, text] : cfg_->attachments()) attached_names.push_back(name), attached_texts.push_back(text);
  meta.put_strings("attachment_names", attached_names);
  meta.put_strings("attachment_texts", attached_texts);
  meta.put("force", static_cast<std::uint8_t>(force_));
  meta.put("threads", worker_threads());
  // On several ranks each rank's own file: its particles (owned, then ghosts, kind by kind).
  meta.put("ranks", comm_->ranks()), meta.put("rank", comm_->rank());
  std::vector<Index> counts, ghosts;
  for (std::size_t k = 0; k < store_.kind_count(); ++k)
    counts.push_back(store_.range(k).size()), ghosts.push_back(store_.ghost_range(k).size());
  StateSection layout(a, "layout/");
  layout.put_vector("counts", counts);
  if (comm_->ranks() > 1) layout.put_vector("ghosts", ghosts);
  StateSection columns(a, "columns/"), info(a, "column_info/");
  for (const auto& [name, col] : store_.columns()) {
    columns.put_view(name, col->data(), col->length() * col->value_size());  // written before the run goes on
    info.put_string(name, fmt::format("{} bytes of {}", col->value_size(), col->value_type().name()));
  }
  resources_.save(a);
  for (std::size_t i = 0; i < systems_.size(); ++i) {
    StateSection out(a, "systems/" + labels_[i] + "/");
    systems_[i]->save(out);
  }
  std::vector<std::string> names;
  std::vector<double> values;
  for (const auto& [n, v] : diagnostics_.values()) names.push_back(n), values.push_back(v);
  StateSection diag(a, "diagnostics/");
  diag.put_strings("names", names), diag.put_vector("values", values);
  return a;
}

void Simulation::take_checkpoint(const std::string& dir, const RunFiles& files, const std::string& name, bool failed) {
  StateArchive a = capture();
  StateSection out(a, "output/");
  files.save(out);
  if (failed) StateSection(a, "meta/").put("failed", std::uint8_t{1});
  if (comm_->ranks() == 1) return write_checkpoint(dir, a, name, !failed);
  // On several ranks every rank writes its own file (collective): all write and sync, agree
  // that all succeeded, then rename; a rank's failure removes every rank's staged file.
  const std::string mine = checkpoint_names(comm_->rank(), comm_->ranks()).current;
  auto agree = [&](std::optional<WriteError> error) {
    std::optional<std::string> what;
    if (error) what = error->what();
    if (const auto f = first_failure(*comm_, what)) {
      discard_checkpoint(dir, mine);
      if (error) throw *error;
      throw WriteError(dir + "/" + checkpoint_names(f->rank, comm_->ranks()).current,
                       fmt::format("rank {} could not write its checkpoint: {}", f->rank, f->message));
    }
  };
  auto attempt = [&](auto&& write) -> std::optional<WriteError> {
    try {
      write();
    } catch (const WriteError& e) {
      return e;
    }
    return std::nullopt;
  };
  agree(attempt([&] { stage_checkpoint(dir, a, mine); }));
  agree(attempt([&] { commit_checkpoint(dir, mine, !failed); }));
}

void Simulation::restore(StateArchive& archive) {
  setup_once();  // what setup() makes from the scene first; the checkpoint's state then replaces it
  std::vector<Index> counts;
  const StateSection layout(archive, "layout/");
  layout.get_vector("counts", counts);
  if (comm_->ranks() > 1) {
    restore_layout_on_ranks(layout, counts);
  } else {
    for (std::size_t k = 0; k < store_.kind_count(); ++k) {
      const Index built = store_.range(k).size();
      if (k >= counts.size() || counts[k] != built)
        throw CheckpointError(fmt::format("it holds {} {} particles; the scene builds {}", k < counts.size() ? counts[k] : -1,
                                          store_.kind_name(k), built));
    }
  }
  const StateSection columns(archive, "columns/"), info(archive, "column_info/");
  for (const auto& [key, bytes] : archive.entries)
    if (key.rfind("columns/", 0) == 0 && !store_.columns().count(key.substr(8)))
      throw CheckpointError(fmt::format("it holds a column '{}' that this scene's systems do not have", key.substr(8)));
  for (auto& [name, col] : store_.columns()) {
    if (!columns.has(name)) throw CheckpointError(fmt::format("it holds no column '{}', which this scene's systems use", name));
    const std::string expected = fmt::format("{} bytes of {}", col->value_size(), col->value_type().name());
    if (info.get_string(name) != expected)
      throw CheckpointError(fmt::format("its column '{}' holds {}, not {}", name, info.get_string(name), expected));
    const auto& bytes = columns.bytes(name);
    if (bytes.size() != col->length() * col->value_size())
      throw CheckpointError(fmt::format("its column '{}' has {} bytes, not {} (damaged)", name, bytes.size(),
                                        col->length() * col->value_size()));
    if (!bytes.empty()) std::memcpy(col->mutable_data(), bytes.data(), bytes.size());
    // The column is in the store now: its bytes go at once, so that a resume never holds the
    // checkpoint's columns beside the store's (they were 250 bytes a particle of the resumed
    // run's peak at 2 mm, kept through its first step).
    std::vector<unsigned char>().swap(archive.entries.at("columns/" + name));
  }
  // A rank's own particles are not those the start gave it: each body's list follows them (on
  // one process the solids' ranges are never reordered, and the lists are the scene's).
  if (comm_->ranks() > 1 && store_.has<BodyId>()) resources_.get<BodyStore>().index_particles(store_.column<BodyId>());
  // What is read after this call (the resources' and systems' sections, the output files'
  // places): everything but the columns, moved, not copied.
  auto shared = std::make_shared<StateArchive>();
  for (auto it = archive.entries.begin(); it != archive.entries.end();)
    if (it->first.rfind("columns/", 0) == 0) it = archive.entries.erase(it);
    else shared->entries.insert(archive.entries.extract(it++));
  resources_.restore(shared);
  for (std::size_t i = 0; i < systems_.size(); ++i) systems_[i]->load(StateSection(*shared, "systems/" + labels_[i] + "/"));
  const StateSection diag(*shared, "diagnostics/");
  const auto names = diag.get_strings("names");
  std::vector<double> values;
  diag.get_vector("values", values);
  if (values.size() != names.size()) throw CheckpointError("its diagnostics have as many names as values (damaged)");
  std::vector<std::pair<std::string, double>> pairs;
  for (std::size_t i = 0; i < names.size(); ++i) pairs.emplace_back(names[i], values[i]);
  diagnostics_.restore(std::move(pairs));
  resume_ = std::move(shared);
}

namespace {

/// Collective: when a rank met a failure (its message in `mine`), every rank throws the lowest
/// failing rank's, named, so all of them stop instead of waiting for it in the next collective.
void throw_if_any_rank_failed(const Communicator& comm, const std::optional<std::string>& mine) {
  if (const auto f = first_failure(comm, mine)) throw CheckpointError(fmt::format("rank {}: {}", f->rank, f->message));
}

/// The step a checkpoint holds.
long checkpoint_step(const StateArchive& a) { return StateSection(a, "resources/clock/").get<long>("step"); }

/// This rank's checkpoint of a run on comm.ranks() ranks (collective). Each rank reads its own
/// DIR/checkpoint.rank<r>.h5 (its .prev if that is missing); if the ranks' files are not all at
/// the same step (a kill inside the renames of one checkpoint, engine/io/checkpoint.hpp), the
/// ranks ahead take their .prev, which must be at the step of the others.
std::pair<std::string, StateArchive> read_rank_checkpoint(const std::string& dir, const Communicator& comm) {

  const auto names = checkpoint_names(comm.rank(), comm.ranks());
  const std::string current = (fs::path(dir) / names.current).string(), previous = (fs::path(dir) / names.previous).string();
  std::string file;
  StateArchive archive;
  std::optional<std::string> failure;
  std::error_code ec;
  try {
    if (fs::is_regular_file(current, ec)) file = current;
    else if (fs::is_regular_file(previous, ec)) file = previous;
    else if (!fs::is_directory(dir, ec))
      throw CheckpointError(fmt::format("{}: no such folder (give the --out folder of a run)", dir));
    else if (fs::is_regular_file(fs::path(dir) / "checkpoint.h5", ec))
      throw CheckpointError(fmt::format("{}: holds the checkpoint of a run on one process (checkpoint.h5); resume it on one: "
                                        "floe resume {}", dir, dir));
    else
      throw CheckpointError(fmt::format("{}: holds no {} (the run wrote none, or on fewer ranks than {})", dir, names.current,
                                        comm.ranks()));
    archive = read_checkpoint(file);
    const StateSection meta(archive, "meta/");
    const int ranks = meta.has("ranks") ? meta.get<int>("ranks") : 1;
    if (ranks != comm.ranks() || (meta.has("rank") && meta.get<int>("rank") != comm.rank()))
      throw CheckpointError(fmt::format("{}: written by a run on {} rank(s); this one has {}: resume it on as many "
                                        "(mpirun -np {}; each rank continues its own slab)", file, ranks, comm.ranks(), ranks));
  } catch (const CheckpointError& e) {
    failure = e.what();
  }
  throw_if_any_rank_failed(comm, failure);
  const long step = checkpoint_step(archive);
  double oldest = -static_cast<double>(step);
  comm.max(std::span<double>(&oldest, 1));
  const long common = static_cast<long>(-oldest);
  try {
    if (step != common) {  // this rank renamed its new checkpoint; some other had not yet
      if (file == previous || !fs::is_regular_file(previous, ec))
        throw CheckpointError(fmt::format("{}: at step {}, the other ranks' at step {}, and no {} to go back to", file, step,
                                          common, names.previous));
      StateArchive older = read_checkpoint(previous);
      if (checkpoint_step(older) != common)
        throw CheckpointError(fmt::format("{}: at step {}, the other ranks' checkpoints at step {}: no step every rank can "
                                          "continue from", previous, checkpoint_step(older), common));
      file = previous, archive = std::move(older);
    }
  } catch (const CheckpointError& e) {
    failure = e.what();
  }
  throw_if_any_rank_failed(comm, failure);
  return {file, std::move(archive)};
}

}  // namespace

// A rank's checkpoint holds its own share: the store takes that layout (owned particles, then
// ghosts, kind by kind) before the columns are copied in. The owned particles summed over the
// ranks must be what the scene builds (the sum is taken before anything is checked, so a rank
// whose file does not fit cannot leave the others waiting in it).
void Simulation::restore_layout_on_ranks(const StateSection& layout, const std::vector<Index>& counts) {
  std::vector<Index> ghosts;
  if (layout.has("ghosts")) layout.get_vector("ghosts", ghosts);
  const std::size_t kinds = store_.kind_count();
  std::vector<double> totals(2 * kinds, 0.0);  // owned now (after the start's split), owned in the file
  const bool fits = counts.size() == kinds && ghosts.size() == kinds;
  for (std::size_t k = 0; k < kinds; ++k) {
    totals[k] = static_cast<double>(store_.owned_range(k).size());
    if (fits) totals[kinds + k] = static_cast<double>(counts[k] - ghosts[k]);
  }
  comm_->sum(totals);
  if (!fits) throw CheckpointError(fmt::format("its layout does not list {} particle kinds (damaged, or another scene)", kinds));
  for (std::size_t k = 0; k < kinds; ++k)
    if (totals[k] != totals[kinds + k] || ghosts[k] < 0 || ghosts[k] > counts[k])
      throw CheckpointError(fmt::format("its ranks hold {:.0f} {} particles; the scene builds {:.0f}", totals[kinds + k],
                                        store_.kind_name(k), totals[k]));
  std::vector<Index> owned(kinds);
  Index total = 0;
  for (std::size_t k = 0; k < kinds; ++k) owned[k] = counts[k] - ghosts[k], total += counts[k];
  store_.reassemble(owned, ghosts, std::vector<Index>(as_size(total), Index{-1}));
}

std::unique_ptr<Simulation> Simulation::resume(const std::string& dir, const SystemRegistry& registry,
                                               const ResumeOptions& options) {
  const Communicator& comm = options.load.distribution ? options.load.distribution->communicator() : serial_communicator();
  std::string file;
  StateArchive archive;
  if (comm.ranks() > 1) {
    if (!options.checkpoint.empty())
      scene_error("--checkpoint {}: on {} ranks each rank resumes from its own {}/checkpoint.rank<r>.h5; leave --checkpoint out",
                  options.checkpoint, comm.ranks(), dir);
    std::tie(file, archive) = read_rank_checkpoint(dir, comm);
  } else {
    file = options.checkpoint.empty() ? newest_checkpoint(dir) : options.checkpoint;
    try {
      archive = read_checkpoint(file);
    } catch (const CheckpointError& e) {
      // A damaged checkpoint.h5: say whether the one before it, beside it, is whole.
      const std::string prev = (fs::path(dir) / "checkpoint.prev.h5").string();
      std::error_code ec;
      if (!options.checkpoint.empty() || fs::path(file).filename() != "checkpoint.h5" || !fs::exists(prev, ec)) throw;
      std::string beside;
      try {
        verify_checkpoint_file(prev);
        beside = fmt::format("; {} beside it is whole (one checkpoint earlier): floe resume {} --checkpoint {}", prev, dir, prev);
      } catch (const CheckpointError& p) {
        beside = fmt::format("; the one before it is damaged too ({})", p.what());
      }
      throw CheckpointError(e.what() + beside);
    }
    const StateSection meta(archive, "meta/");
    if (meta.has("ranks") && meta.get<int>("ranks") > 1)
      throw CheckpointError(fmt::format("{}: written by rank {} of a run on {} ranks; resume that run on as many: "
                                        "mpirun -np {} floe resume {}", file, meta.get<int>("rank"), meta.get<int>("ranks"),
                                        meta.get<int>("ranks"), dir));
  }
  std::unique_ptr<Simulation> sim;
  std::optional<std::string> failure;  // on several ranks: what went wrong on this one
  try {
    const StateSection meta(archive, "meta/");
    if (meta.has("failed"))
      throw CheckpointError("it holds the state of a step that failed (a post-mortem, not a point to continue from); "
                            "resume from checkpoint.h5, the last good one");
    LoadOptions load = options.load;
    load.force = load.force || meta.get<std::uint8_t>("force") != 0;
    const std::string text = meta.get_string("scene_text");
    auto cfg = SceneConfig::from_string(text, meta.get_string("scene_file"));
    // The files the scene named (CSV tables) as they were read, not as they are now (a
    // checkpoint of a scene that names none may not hold the lists).
    std::vector<std::string> names, texts;
    if (meta.has("attachment_names")) names = meta.get_strings("attachment_names"), texts = meta.get_strings("attachment_texts");
    if (names.size() != texts.size()) throw CheckpointError("its list of the scene's files is damaged");
    std::map<std::string, std::string> attached;
    for (std::size_t i = 0; i < names.size(); ++i) attached.emplace(names[i], texts[i]);
    cfg->set_attachments(std::move(attached));
    sim.reset(new Simulation(cfg, text, meta.get_strings("overrides"), registry, load));
    if (!meta.has("run_id")) throw CheckpointError("it names no run (damaged)");
    sim->run_id_ = meta.get_string("run_id");
    sim->restore(archive);  // moves the archive's entries into the run (sim->resume_)
    if (!StateSection(*sim->resume_, "").has("output/next_output"))
      throw CheckpointError("it holds no output state (damaged)");
  } catch (const CheckpointError& e) {
    if (comm.ranks() == 1) throw CheckpointError(fmt::format("{}: {}", file, e.what()));
    failure = fmt::format("{}: {}", file, e.what());
  } catch (const SceneError& e) {
    if (comm.ranks() == 1) throw;
    failure = fmt::format("{}: its scene: {}", file, e.what());
  }
  if (comm.ranks() > 1) throw_if_any_rank_failed(comm, failure);
  const int threads_then = StateSection(*sim->resume_, "meta/").get<int>("threads");
  const int threads_now = worker_threads();
  if (threads_then != threads_now && comm.rank() == 0)
    engine::print_stderr("floe: note: {} was written by a run on {} threads; this one has {}: the sums are the same to "
                       "round-off, not to the last digit (--threads {} gives the same digits)\n",
               file, threads_then, threads_now, threads_then);
  auto& clock = sim->resources_.get<Clock>();
  if (options.end_time) {
    if (!(*options.end_time > clock.time))
      scene_error("--end-time {}: the checkpoint is at t = {} s (step {}); give a later time", *options.end_time, clock.time,
                  clock.step);
    clock.end_time = *options.end_time;
    // As the scene's end_time is checked (mps/time_step, [output]): a run that cannot finish is
    // refused, not started.
    const double left = clock.end_time - clock.time;
    const double steps = clock.dt > 0 ? left / clock.dt : 0.0;
    if (!(steps <= 1e8) && !sim->force_)
      scene_error("--end-time {}: {:.4g} s more at the checkpoint's step of {:.4g} s needs about {:.3g} steps; accepted: at most "
                  "1e8 (a nearer --end-time, or --force to run anyway)", *options.end_time, left, clock.dt, steps);
    const auto& out = sim->desc_.output;
    for (const auto& [key, every] : {std::pair{"every", out.every}, std::pair{"snapshot_every", out.snapshot_every}})
      if (!(left / every <= 1e7))
        scene_error("--end-time {}: gives {:.3g} outputs at [output] {} = {} s; accepted: at most 1e7", *options.end_time,
                    left / every, key, every);
  }
  sim->desc_.end_time = clock.end_time;
  return sim;
}

}  // namespace engine
