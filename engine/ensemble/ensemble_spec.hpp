// SPDX-License-Identifier: MIT
#pragma once
/// @file An ensemble: N members of one scene, each with some of its numbers perturbed.
///
/// A scene declares what varies in `[ensemble]` and `[[ensemble.vary]]`:
///
///     [ensemble]
///     members = 12                          # default for --members
///     seed = 1                              # default for --seed
///
///     [[ensemble.vary]]
///     key = "floe_array.0.offsets"          # a --set path to a number, list or table of rows
///     distribution = "uniform"              # uniform: +-width; normal: standard deviation width
///     width = 0.0008
///     mode = "add"                          # add: base + draw; scale: base * (1 + draw)
///     bounds = [-0.0008, 0.0008]            # of the value; draws outside are drawn again
///
/// Each number of the key gets its own draw (`draws = "one"`: one draw for all, a scale on a
/// vector); `columns` picks the columns of a table of rows that vary (a gate's history: not t).
/// The member's values become `--set` overrides of a plain `floe run`, so a member is exactly the
/// run of its perturbed scene. Draws come from SplitMix64 and floe's own uniform and normal
/// transforms: the same seed gives the same members on every platform and standard library (the
/// <random> distributions differ between libraries), and member m's values do not depend on how
/// many members the ensemble has. Nothing here knows what the keys mean.
#include "engine/scene/config.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace engine {

/// The numbers a key holds in the scene, as rows (a number: 1 x 1, a list of n: n x 1).
struct KeyValue {
  enum class Shape { Number, List, Rows } shape = Shape::Number;
  std::vector<std::vector<double>> rows;
  /// TOML text of these numbers in this shape, every number to its last bit ("0.0040000000000000001").
  std::string toml() const;
};

struct VaryEntry {
  std::string key;       ///< --set path
  std::string where;     ///< "file:line: [[ensemble.vary]] #i (key)", for messages
  enum class Distribution { Uniform, Normal } distribution = Distribution::Uniform;
  double width = 0.0;    ///< uniform: half-width; normal: standard deviation (of the draw)
  enum class Mode { Add, Scale } mode = Mode::Add;
  std::optional<std::pair<double, double>> bounds;  ///< of the value
  bool one_draw = false;                            ///< one draw shared by every number of the key
  std::vector<std::size_t> columns;                 ///< of a table of rows; empty: all
  KeyValue base;                                    ///< the value in the scene (after --set)

  bool varies(std::size_t column) const;
  /// The value a draw d gives the number `base_value`.
  double apply(double base_value, double draw) const;
  /// The range a number can reach: [base - w, base + w] (scaled: base (1 -+ w)) cut by bounds;
  /// a normal's is its bounds.
  std::pair<double, double> range(double base_value) const;
  /// Column names in ensemble.csv: key, key[i] or key[i][j], one per number that varies.
  std::vector<std::string> column_names() const;
};

struct EnsembleSpec {
  long members = 0;          ///< 0: not given (the command line must)
  std::uint64_t seed = 1;
  std::vector<VaryEntry> vary;
  bool declared() const { return !vary.empty(); }
};

/// Reads `[ensemble]` (present in any scene; a plain run checks its tables and ignores it). For
/// `floe ensemble` (SceneConfig::resolve_ensemble) the base values are read from the scene as it
/// stands (after --set), and a key that is absent, not a number, list or table of numbers, or
/// names a CSV file is refused here.
EnsembleSpec read_ensemble(ConfigTable& root, SceneConfig& cfg);

/// One member's values: for each vary entry, its key's value after the draws.
struct MemberDraw {
  std::vector<KeyValue> values;
  /// The `--set KEY=VALUE` overrides that make the member.
  std::vector<std::string> overrides(const EnsembleSpec& spec) const;
  /// The numbers that vary, in the order of column_names() of every entry.
  std::vector<double> varied_numbers(const EnsembleSpec& spec) const;
};

/// Member `member` (from 0) of the ensemble seeded with `seed`. Throws SceneError naming the
/// entry if its bounds keep rejecting draws (they hold almost none of the distribution).
MemberDraw draw_member(const EnsembleSpec& spec, std::uint64_t seed, long member);

/// The extremes worth building to prove the bounds safe, one entry at a time (the others at
/// their base): every number at its lower end, every number at its upper end, and for each pair
/// of rows every pattern of ends with the two rows moving towards each other (the case that
/// closes a gap between two floes). Each is a set of overrides and a description.
struct Corner {
  std::string description;
  std::vector<std::string> overrides;
};
std::vector<Corner> bound_corners(const EnsembleSpec& spec);

}  // namespace engine
