// SPDX-License-Identifier: MIT
#pragma once
/// @file Typed, self-describing access to a TOML scene file.
///
/// Every reader states the key, its type, its default (or that it is required), its accepted
/// range and one line of documentation. The accepted keys of each table are recorded as they are
/// read; after the whole scene has been read (engine, then every system), check_unknown_keys()
/// turns any key nobody asked for into one error that names the file, line, key and the keys
/// that are accepted there. Nothing falls back silently.
#include "engine/core/error.hpp"
#include "engine/core/types.hpp"

#include <toml++/toml.h>

#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace engine {

/// Accepted interval of a number. Exclusive bounds let "> 0" be said exactly.
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false, max_exclusive = false;
  static Bounds positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Bounds open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  bool accepts(double v) const;
  std::string describe() const;
};

/// One documented key, for `floe check --keys` and error messages.
struct KeyDoc {
  std::string type, doc, fallback;
};

/// The parsed scene plus the bookkeeping of which keys were accepted where.
class SceneConfig {
 public:
  /// Parses `file`; a missing or malformed file is a SceneError naming it.
  static std::shared_ptr<SceneConfig> load(const std::string& file);
  static std::shared_ptr<SceneConfig> from_string(const std::string& text, const std::string& name);
  /// Applies a command-line override "a.b.c=VALUE" (VALUE parsed as TOML, else a string).
  void set_override(const std::string& assignment);
  /// Throws SceneError for the first key nobody asked for.
  void check_unknown_keys() const;

  const std::string& file() const { return file_; }
  toml::table& root() { return root_; }
  /// `--force`: run a scene the resource checks would refuse (more memory than the machine has,
  /// more than 1e8 steps). Only those checks read it; a meaningless parameter is refused anyway.
  void set_force(bool force) { force_ = force; }
  bool force() const { return force_; }
  /// `floe ensemble`: resolve every `[[ensemble.vary]]` key to its value in the scene. A plain
  /// run only checks the tables' own keys, so a scene edited to drop a varied key (a gate given
  /// a history instead of `velocity`) still runs.
  void set_resolve_ensemble(bool resolve) { resolve_ensemble_ = resolve; }
  bool resolve_ensemble() const { return resolve_ensemble_; }
  /// Memory the resource estimate may plan for [bytes]; 0: what the machine (and any ulimit or
  /// cgroup limit) allows. The fuzzer sets a small one so that no input builds for minutes.
  void set_memory_limit(double bytes) { memory_limit_ = bytes; }
  double memory_limit() const { return memory_limit_; }
  void accept(const std::string& table_path, const std::string& key, KeyDoc doc);
  /// The keys read from one element of an array of tables (one [[observable]]): each element
  /// is checked against its own keys, not the union over the elements (a probe's table may
  /// not hold a profile's keys).
  void accept_in(const toml::table* element, const std::string& key) { accepted_in_[element].insert(key); }
  const std::map<std::string, std::map<std::string, KeyDoc>>& accepted() const { return accepted_; }
  std::string where(const toml::node* n) const;  ///< "file:line"
  /// The text of a file the scene names (a CSV table), by the path as written there, relative to
  /// the scene file's folder. Read once and kept: a checkpoint stores it, so a resumed run reads
  /// the same numbers if the file has changed or gone. Throws SceneError naming `key_where`.
  const std::string& attachment(const std::string& path, const std::string& key_where);
  const std::map<std::string, std::string>& attachments() const { return attachments_; }
  void set_attachments(std::map<std::string, std::string> a) { attachments_ = std::move(a); }

 private:
  void check_table(const toml::table& t, const std::string& path) const;
  std::string file_;
  bool force_ = false;
  bool resolve_ensemble_ = false;
  double memory_limit_ = 0.0;
  toml::table root_;
  std::map<std::string, std::map<std::string, KeyDoc>> accepted_;
  std::map<const toml::table*, std::set<std::string>> accepted_in_;
  std::map<std::string, std::string> attachments_;
};

/// The largest magnitude an element of a vector key may have (a coordinate [m], a velocity
/// [m/s], an acceleration [m/s^2]).
inline constexpr double kLargestVectorElement = 1e6;

/// A view of one table of the scene (the root, `[time]`, one `[[fluid_block]]`, ...).
class ConfigTable {
 public:
  ConfigTable(std::shared_ptr<SceneConfig> cfg, const toml::table* tbl, std::string path,
              std::string accept_path);

  const std::string& path() const { return path_; }
  bool has(std::string_view key) const { return tbl_ && tbl_->contains(key); }
  const SceneConfig& scene() const { return *cfg_; }

  double get_real(std::string_view key, double fallback, Bounds b, std::string_view doc);
  double require_real(std::string_view key, Bounds b, std::string_view doc);
  std::optional<double> optional_real(std::string_view key, Bounds b, std::string_view doc);
  long get_int(std::string_view key, long fallback, Bounds b, std::string_view doc);
  bool get_bool(std::string_view key, bool fallback, std::string_view doc);
  std::string get_choice(std::string_view key, std::string fallback, const std::vector<std::string>& accepted,
                         std::string_view doc);
  std::string require_string(std::string_view key, std::string_view doc);
  std::string get_string(std::string_view key, std::string fallback, std::string_view doc);
  /// A vector of `dim` numbers; in 2D scenes it is written [x, z] and returned as (x, 0, z).
  Vec3 require_vector(std::string_view key, int dim, std::string_view doc);
  Vec3 get_vector(std::string_view key, int dim, Vec3 fallback, std::string_view doc);
  std::vector<double> get_real_list(std::string_view key, std::vector<double> fallback, Bounds b,
                                    std::string_view doc);
  std::vector<std::string> get_string_list(std::string_view key, std::vector<std::string> fallback,
                                           std::string_view doc);
  /// Rows of `columns` finite numbers each (named by `header`, e.g. "t, vx, vy, vz"): an inline
  /// array of arrays, or a string naming a CSV file (relative to the scene file; '#' comments,
  /// blank lines and one header line of names are skipped). Absent: no rows.
  std::vector<std::vector<double>> get_rows(std::string_view key, std::size_t columns, std::string_view header,
                                            std::string_view doc);

  /// A sub-table; an absent one reads as empty (its keys then all take their defaults).
  ConfigTable table(std::string_view key, std::string_view doc);
  /// Entries of an array of tables `[[key]]`.
  std::vector<ConfigTable> tables(std::string_view key, std::string_view doc);

  /// Error about `key` of this table: "file:line: [path] key: message".
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  const toml::node* node(std::string_view key) const;
  std::string qualified(std::string_view key) const;
  void record(std::string_view key, std::string type, std::string_view doc, std::string fallback);
  std::shared_ptr<SceneConfig> cfg_;
  const toml::table* tbl_;
  std::string path_, accept_path_;
};

/// A name that ends up as a CSV header or cell (observables.csv, bodies.csv): `name` itself, or
/// a failure at `key` for the empty name or a character that would break a row.
const std::string& checked_name(ConfigTable& t, std::string_view key, const std::string& name);

}  // namespace engine
