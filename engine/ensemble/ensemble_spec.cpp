// SPDX-License-Identifier: MIT
#include "engine/ensemble/ensemble_spec.hpp"

#include "engine/ensemble/random.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace engine {

namespace {

std::string exact_number(double x) {
  std::string s = fmt::format("{:.17g}", x);
  if (s.find_first_of(".eni") == std::string::npos) s += ".0";  // a TOML float, not an integer
  return s;
}

/// The node a --set path names, by the rules of SceneConfig::set_override (an array of tables is
/// indexed by the next part); null if there is none.
const toml::node* find_key(const toml::table& root, const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (parts.empty() || key.back() == '.') return nullptr;
  const toml::table* t = &root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const toml::node* child = t->get(parts[i]);
    if (!child || i + 1 == parts.size()) return child;
    if (const auto* arr = child->as_array(); arr && i + 2 < parts.size()) {
      const std::string& idx = parts[i + 1];
      if (idx.empty() || idx.find_first_not_of("0123456789") != std::string::npos || idx.size() > 6) return nullptr;
      const auto* entry = arr->get(std::stoul(idx));
      if (!entry || !entry->is_table()) return nullptr;
      t = entry->as_table();
      ++i;
      continue;
    }
    t = child->as_table();
    if (!t) return nullptr;
  }
  return nullptr;
}

std::optional<double> number_of(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

std::string describe_range(double lo, double hi) { return fmt::format("[{:.6g}, {:.6g}]", lo, hi); }

/// The entry's base value from the scene (after --set), and its columns and bounds checked
/// against it: only `floe ensemble` needs it (SceneConfig::resolve_ensemble).
void resolve_key(ConfigTable& v, VaryEntry& entry, const std::vector<double>& columns, SceneConfig& cfg) {
  const toml::node* n = find_key(cfg.root(), entry.key);
  if (!n)
    v.fail("key", fmt::format("'{}' is not in the scene; accepted: the --set path of a number, list or table of rows that "
                              "the scene gives (write its base value there, e.g. offsets = [[0, 0], [0, 0]])", entry.key));
  if (n->is_string())
    v.fail("key", fmt::format("'{}' names a file ({}); write its table inline to vary it", entry.key, n->as_string()->get()));
  if (n->is_integer())
    v.fail("key", fmt::format("'{}' is an integer; only real numbers vary (write {}.0 if it is one)", entry.key,
                              n->as_integer()->get()));
  if (const auto x = number_of(*n)) {
    entry.base = {KeyValue::Shape::Number, {{*x}}};
  } else if (const auto* arr = n->as_array(); arr && !arr->empty()) {
    entry.base.shape = arr->front().is_array() ? KeyValue::Shape::Rows : KeyValue::Shape::List;
    for (const auto& item : *arr) {
      std::vector<double> row;
      if (entry.base.shape == KeyValue::Shape::List) {
        if (const auto x2 = number_of(item)) row.push_back(*x2);
      } else if (const auto* r = item.as_array()) {
        for (const auto& c : *r)
          if (const auto x2 = number_of(c)) row.push_back(*x2);
        if (row.size() != r->size() || row.empty()) row.clear();
      }
      if (row.empty() || (!entry.base.rows.empty() && row.size() != entry.base.rows.front().size()))
        v.fail("key", fmt::format("'{}' is an array of mixed shapes; accepted: a number, a list of numbers or rows of equal "
                                  "length", entry.key));
      entry.base.rows.push_back(std::move(row));
    }
  } else {
    v.fail("key", fmt::format("'{}' is not a number, a list or a table of rows of numbers", entry.key));
  }
  const std::size_t ncols = entry.base.rows.front().size();
  for (double c : columns) {
    if (c != std::floor(c) || c >= static_cast<double>(ncols))
      v.fail("columns", fmt::format("{} is not a column of '{}': accepted whole numbers 0 to {}", c, entry.key, ncols - 1));
    if (entry.base.shape != KeyValue::Shape::Rows) v.fail("columns", "only a table of rows has columns");
    entry.columns.push_back(static_cast<std::size_t>(c));
  }
  if (entry.bounds)
    for (std::size_t i = 0; i < entry.base.rows.size(); ++i)
      for (std::size_t j = 0; j < ncols; ++j) {
        const double b = entry.base.rows[i][j];
        if (entry.varies(j) && (b < entry.bounds->first || b > entry.bounds->second))
          v.fail("bounds", fmt::format("the base value {} of {} (row {}) lies outside {}; the bounds must hold it", b, entry.key,
                                       i, describe_range(entry.bounds->first, entry.bounds->second)));
      }
}

}  // namespace

std::string KeyValue::toml() const {
  auto list = [](const std::vector<double>& r) {
    std::string s = "[";
    for (std::size_t i = 0; i < r.size(); ++i) s += (i ? ", " : "") + exact_number(r[i]);
    return s + "]";
  };
  if (shape == Shape::Number) return exact_number(rows.at(0).at(0));
  if (shape == Shape::List) {
    std::vector<double> flat;
    for (const auto& r : rows) flat.push_back(r.at(0));
    return list(flat);
  }
  std::string s = "[";
  for (std::size_t i = 0; i < rows.size(); ++i) s += (i ? ", " : "") + list(rows[i]);
  return s + "]";
}

bool VaryEntry::varies(std::size_t column) const {
  return columns.empty() || std::find(columns.begin(), columns.end(), column) != columns.end();
}

double VaryEntry::apply(double base_value, double draw) const {
  return mode == Mode::Add ? base_value + draw : base_value * (1.0 + draw);
}

std::pair<double, double> VaryEntry::range(double base_value) const {
  if (distribution == Distribution::Normal) return *bounds;  // required for a normal
  double lo = apply(base_value, -width), hi = apply(base_value, width);
  if (lo > hi) std::swap(lo, hi);
  if (bounds) lo = std::max(lo, bounds->first), hi = std::min(hi, bounds->second);
  return {lo, hi};
}

std::vector<std::string> VaryEntry::column_names() const {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < base.rows.size(); ++i)
    for (std::size_t j = 0; j < base.rows[i].size(); ++j) {
      if (!varies(j)) continue;
      if (base.shape == KeyValue::Shape::Number) names.push_back(key);
      else if (base.shape == KeyValue::Shape::List) names.push_back(fmt::format("{}[{}]", key, i));
      else names.push_back(fmt::format("{}[{}][{}]", key, i, j));
    }
  return names;
}

EnsembleSpec read_ensemble(ConfigTable& root, SceneConfig& cfg) {
  EnsembleSpec spec;
  auto e = root.table("ensemble", "what `floe ensemble` varies between its members (a plain run ignores it)");
  spec.members = e.get_int("members", 0, Bounds::closed(0, 100000), "members when --members is not given (0: give --members)");
  spec.seed = static_cast<std::uint64_t>(
      e.get_int("seed", 1, Bounds::closed(0, 9007199254740992.0), "seed of the draws when --seed is not given"));
  auto entries = e.tables("vary", "one key that varies between members: a number, a list or a table of rows");
  for (std::size_t k = 0; k < entries.size(); ++k) {
    auto& v = entries[k];
    VaryEntry entry;
    entry.key = v.require_string("key", "the --set path of the number(s) that vary, e.g. \"floe_array.0.offsets\"");
    entry.where = fmt::format("{}: [[ensemble.vary]] #{} (key = \"{}\")", cfg.file(), k, entry.key);
    entry.distribution = v.get_choice("distribution", "uniform", {"uniform", "normal"},
                                      "uniform: base +- width; normal: standard deviation width, cut at bounds") == "normal"
                             ? VaryEntry::Distribution::Normal
                             : VaryEntry::Distribution::Uniform;
    entry.width = v.require_real("width", Bounds::positive(),
                                 "half-width (uniform) or standard deviation (normal) of the draw; a fraction for mode = \"scale\"");
    entry.mode = v.get_choice("mode", "add", {"add", "scale"}, "add: base + draw; scale: base * (1 + draw)") == "scale"
                     ? VaryEntry::Mode::Scale
                     : VaryEntry::Mode::Add;
    const auto bounds = v.get_real_list("bounds", {}, Bounds{}, "[lo, hi] the value must stay in; draws outside are drawn again");
    if (!bounds.empty()) {
      if (bounds.size() != 2 || !(bounds[1] > bounds[0])) v.fail("bounds", "two numbers [lo, hi] with lo < hi");
      entry.bounds = std::pair{bounds[0], bounds[1]};
    }
    if (entry.distribution == VaryEntry::Distribution::Normal && !entry.bounds)
      v.fail("bounds", "a normal draw reaches any value: give bounds = [lo, hi] for the value");
    entry.one_draw = v.get_choice("draws", "each", {"each", "one"},
                                  "each: every number its own draw; one: one draw for all (a scale on a vector)") == "one";
    const auto columns = v.get_real_list("columns", {}, Bounds::non_negative(),
                                         "columns of a table of rows that vary, from 0 (default all; a history: not t)");
    for (std::size_t k2 = 0; k2 < k; ++k2)
      if (spec.vary[k2].key == entry.key) v.fail("key", fmt::format("'{}' varies in entry #{} already", entry.key, k2));

    for (double c : columns)
      if (c != std::floor(c)) v.fail("columns", fmt::format("{} is not a column: accepted whole numbers from 0", c));
    if (cfg.resolve_ensemble()) resolve_key(v, entry, columns, cfg);
    spec.vary.push_back(std::move(entry));
  }
  return spec;
}

std::vector<std::string> MemberDraw::overrides(const EnsembleSpec& spec) const {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < spec.vary.size(); ++k) out.push_back(spec.vary[k].key + "=" + values.at(k).toml());
  return out;
}

std::vector<double> MemberDraw::varied_numbers(const EnsembleSpec& spec) const {
  std::vector<double> out;
  for (std::size_t k = 0; k < spec.vary.size(); ++k)
    for (const auto& row : values.at(k).rows)
      for (std::size_t j = 0; j < row.size(); ++j)
        if (spec.vary[k].varies(j)) out.push_back(row[j]);
  return out;
}

MemberDraw draw_member(const EnsembleSpec& spec, std::uint64_t seed, long member) {
  SplitMix64 rng = member_stream(seed, static_cast<std::uint64_t>(member));
  constexpr int kMostTries = 1000;
  MemberDraw m;
  for (const auto& e : spec.vary) {
    auto one = [&] { return e.width * (e.distribution == VaryEntry::Distribution::Normal ? rng.normal() : 2.0 * rng.uniform() - 1.0); };
    auto inside = [&](double x) { return !e.bounds || (x >= e.bounds->first && x <= e.bounds->second); };
    KeyValue value = e.base;
    auto refuse = [&] {
      throw SceneError(fmt::format("{}: {} draws in a row fell outside bounds {}; accepted: bounds that hold a fair part of "
                                   "the distribution around the base value",
                                   e.where, kMostTries, describe_range(e.bounds->first, e.bounds->second)));
    };
    if (e.one_draw) {
      for (int tries = 0;; ++tries) {
        if (tries == kMostTries) refuse();
        const double d = one();
        bool ok = true;
        for (std::size_t i = 0; i < value.rows.size(); ++i)
          for (std::size_t j = 0; j < value.rows[i].size(); ++j)
            if (e.varies(j)) ok = ok && inside(value.rows[i][j] = e.apply(e.base.rows[i][j], d));
        if (ok) break;
      }
    } else {
      for (std::size_t i = 0; i < value.rows.size(); ++i)
        for (std::size_t j = 0; j < value.rows[i].size(); ++j) {
          if (!e.varies(j)) continue;
          for (int tries = 0;; ++tries) {
            if (tries == kMostTries) refuse();
            if (inside(value.rows[i][j] = e.apply(e.base.rows[i][j], one()))) break;
          }
        }
    }
    m.values.push_back(std::move(value));
  }
  return m;
}

std::vector<Corner> bound_corners(const EnsembleSpec& spec) {
  std::vector<Corner> corners;
  for (const auto& e : spec.vary) {
    auto at = [&](auto end_of) {
      KeyValue v = e.base;
      for (std::size_t i = 0; i < v.rows.size(); ++i)
        for (std::size_t j = 0; j < v.rows[i].size(); ++j)
          if (e.varies(j)) v.rows[i][j] = end_of(i, j);
      return v;
    };
    auto lower = [&](std::size_t i, std::size_t j) { return e.range(e.base.rows[i][j]).first; };
    auto upper = [&](std::size_t i, std::size_t j) { return e.range(e.base.rows[i][j]).second; };
    corners.push_back({fmt::format("{}: every number at its lower end", e.where), {e.key + "=" + at(lower).toml()}});
    corners.push_back({fmt::format("{}: every number at its upper end", e.where), {e.key + "=" + at(upper).toml()}});
    if (e.one_draw || e.base.rows.size() < 2) continue;
    std::vector<std::size_t> cols;
    for (std::size_t j = 0; j < e.base.rows.front().size(); ++j)
      if (e.varies(j)) cols.push_back(j);
    if (cols.size() > 4) continue;  // 2^c patterns a pair: the two ends above and the members' own scenes must do
    for (std::size_t a = 0; a < e.base.rows.size(); ++a)
      for (std::size_t b = a + 1; b < e.base.rows.size(); ++b)
        for (unsigned pattern = 0; pattern < (1u << cols.size()); ++pattern) {
          KeyValue v = e.base;
          std::string ends;
          for (std::size_t c = 0; c < cols.size(); ++c) {
            const bool up = (pattern >> c) & 1u;
            const std::size_t j = cols[c];
            v.rows[a][j] = up ? upper(a, j) : lower(a, j);
            v.rows[b][j] = up ? lower(b, j) : upper(b, j);
            ends += up ? '+' : '-';
          }
          corners.push_back({fmt::format("{}: rows {} and {} at opposite ends ({} / the reverse, by column)", e.where, a, b, ends),
                             {e.key + "=" + v.toml()}});
        }
  }
  return corners;
}

}  // namespace engine
