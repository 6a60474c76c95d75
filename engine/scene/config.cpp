// SPDX-License-Identifier: MIT
#include "engine/scene/config.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace engine {

bool Bounds::accepts(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_exclusive ? !(v > min) : !(v >= min)) return false;
  if (max_exclusive ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Bounds::describe() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max)
    return fmt::format("a number in {}{}, {}{}", min_exclusive ? "(" : "[", min, max, max_exclusive ? ")" : "]");
  if (has_min) return fmt::format("a number {} {}", min_exclusive ? ">" : ">=", min);
  if (has_max) return fmt::format("a number {} {}", max_exclusive ? "<" : "<=", max);
  return "a finite number";
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string join_path(const std::string& base, std::string_view key) {
  return base.empty() ? std::string(key) : base + "." + std::string(key);
}

std::string table_label(const std::string& path) { return path.empty() ? "the top level" : "[" + path + "]"; }

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

}  // namespace

std::shared_ptr<SceneConfig> SceneConfig::load(const std::string& file) {
  std::error_code ec;
  const bool found = std::filesystem::exists(file, ec);
  if (ec) scene_error("{}: cannot open the scene file ({}); give a readable .toml file", file, ec.message());  // e.g. a symlink loop
  if (!found) scene_error("{}: scene file not found", file);
  if (std::filesystem::is_directory(file, ec))
    scene_error("{}: is a folder, not a scene file; give one .toml file in it ({}/<name>.toml)", file, file);
  {
    errno = 0;
    std::ifstream probe(file);
    if (!probe)
      scene_error("{}: cannot be read ({}); give a readable .toml file", file,
                  errno ? std::strerror(errno) : "cannot be opened");
  }
  auto cfg = std::make_shared<SceneConfig>();
  cfg->file_ = file;
  try {
    cfg->root_ = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    scene_error("{}:{}: not valid TOML: {}", file, e.source().begin.line, e.description());
  }
  return cfg;
}

std::shared_ptr<SceneConfig> SceneConfig::from_string(const std::string& text, const std::string& name) {
  auto cfg = std::make_shared<SceneConfig>();
  cfg->file_ = name;
  try {
    cfg->root_ = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    scene_error("{}:{}: not valid TOML: {}", name, e.source().begin.line, e.description());
  }
  return cfg;
}

void SceneConfig::set_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    scene_error("--set '{}': expected KEY=VALUE, e.g. --set spacing=0.004", assignment);
  if (assignment.find_first_of("\n\r") != std::string::npos)
    scene_error("--set '{}': one KEY=VALUE per --set, on one line (give each assignment its own --set)", assignment);
  std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  // KEY+=VALUE appends to an array (an array of tables takes an inline table):
  // --set 'observable+={type = "energy_gain", name = "energy_gain_J"}'.
  const bool append = key.size() > 1 && key.back() == '+';
  if (append) key.pop_back();
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (key.back() == '.' || std::find(parts.begin(), parts.end(), std::string()) != parts.end())
    scene_error("--set {}: a key part is empty (two dots, or a dot at an end); e.g. --set system.mps/pressure_poisson.tolerance=1e-6",
                key);
  toml::table* t = &root_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    auto* child = t->get(parts[i]);
    if (!child) {
      t->insert(parts[i], toml::table{});
      child = t->get(parts[i]);
    }
    // An array of tables is indexed by the next part: --set floe.0.density=990.
    if (auto* arr = child->as_array(); arr && i + 2 < parts.size()) {
      const std::string& idx = parts[i + 1];
      const bool number = !idx.empty() && idx.find_first_not_of("0123456789") == std::string::npos;
      if (!number || std::stoul(idx) >= arr->size() || !arr->get(std::stoul(idx))->is_table())
        scene_error("--set {}: '{}' has {} table(s); index it from 0 (e.g. {}.0.{})", key, parts[i], arr->size(), parts[i],
                    parts.back());
      t = arr->get(std::stoul(idx))->as_table();
      ++i;
      continue;
    }
    if (!child->is_table())
      scene_error("--set {}: '{}' is {}, not a table", key, parts[i], type_name(*child));
    t = child->as_table();
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // not a TOML value: take it as a string
  }
  if (append) {
    toml::node* target = t->get(parts.back());
    if (!target) {
      t->insert(parts.back(), toml::array{});
      target = t->get(parts.back());
    }
    auto* arr = target->as_array();
    if (!arr) scene_error("--set {}+=: '{}' is {}, not an array", key, parts.back(), type_name(*target));
    const toml::node& v = *parsed.get("v");
    if (!arr->empty() && arr->front().type() != v.type())
      scene_error("--set {}+=: '{}' holds {}, the value is {}", key, parts.back(), type_name(arr->front()), type_name(v));
    arr->push_back(v);
    return;
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

void SceneConfig::accept(const std::string& table_path, const std::string& key, KeyDoc doc) {
  accepted_[table_path].emplace(key, std::move(doc));
}

std::string SceneConfig::where(const toml::node* n) const {
  if (n && n->source().begin.line > 0) return fmt::format("{}:{}", file_, n->source().begin.line);
  return file_;
}

const std::string& SceneConfig::attachment(const std::string& path, const std::string& key_where) {
  if (auto it = attachments_.find(path); it != attachments_.end()) return it->second;
  std::filesystem::path full(path);
  if (full.is_relative()) full = std::filesystem::path(file_).parent_path() / full;
  // A regular file only (not a folder, a device or a pipe that never ends), of a size a table
  // of points can have.
  constexpr std::uintmax_t kMaxBytes = 64u << 20;
  std::error_code ec;
  const bool regular = std::filesystem::is_regular_file(full, ec);
  std::ifstream in;
  if (regular) in.open(full, std::ios::binary);
  if (!regular || !in)
    scene_error("{}: cannot read '{}' ({}; a relative path is taken from the scene file's folder); give a readable CSV file",
                key_where, path, full.string());
  if (const auto bytes = std::filesystem::file_size(full, ec); !ec && bytes > kMaxBytes)
    scene_error("{}: '{}' holds {} bytes; a table of points up to {} MiB is accepted", key_where, path, bytes, kMaxBytes >> 20);
  std::stringstream text;
  text << in.rdbuf();
  const std::string contents = text.str();
  if (contents.find('\0') != std::string::npos) scene_error("{}: '{}' is not a text file; give a CSV file", key_where, path);
  return attachments_.emplace(path, contents).first->second;
}

void SceneConfig::check_unknown_keys() const { check_table(root_, ""); }

void SceneConfig::check_table(const toml::table& t, const std::string& path) const {
  static const std::map<std::string, KeyDoc> kNone;
  auto it = accepted_.find(path);
  std::map<std::string, KeyDoc> keys = it == accepted_.end() ? kNone : it->second;
  // An element of an array of tables: only the keys read from this element (its type's).
  if (const auto own = accepted_in_.find(&t); own != accepted_in_.end()) {
    std::map<std::string, KeyDoc> mine;
    for (const auto& k : own->second) mine.emplace(k, keys.count(k) ? keys.at(k) : KeyDoc{});
    keys = std::move(mine);
  }
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (!keys.count(key)) {
      std::vector<std::string> names;
      std::string best;
      std::size_t best_d = 3;
      for (const auto& [name, doc] : keys) {
        names.push_back(name);
        const auto d = edit_distance(key, name);
        if (d < best_d) best_d = d, best = name;
      }
      const std::string hint = best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best);
      scene_error("{}: unknown key '{}' in {}{}; accepted there: {}", where(&v), key, table_label(path), hint,
                  names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", ")));
    }
    const std::string child = join_path(path, key);
    if (const auto* sub = v.as_table()) {
      check_table(*sub, child);
    } else if (const auto* arr = v.as_array(); arr && arr->is_array_of_tables()) {
      for (const auto& e : *arr) check_table(*e.as_table(), child + "[]");
    }
  }
}

// ---------------------------------------------------------------------------------------------

ConfigTable::ConfigTable(std::shared_ptr<SceneConfig> cfg, const toml::table* tbl, std::string path,
                         std::string accept_path)
    : cfg_(std::move(cfg)), tbl_(tbl), path_(std::move(path)), accept_path_(std::move(accept_path)) {}

const toml::node* ConfigTable::node(std::string_view key) const { return tbl_ ? tbl_->get(key) : nullptr; }

std::string ConfigTable::qualified(std::string_view key) const {
  return path_.empty() ? std::string(key) : fmt::format("[{}] {}", path_, key);
}

void ConfigTable::fail(std::string_view key, const std::string& message) const {
  const toml::node* n = node(key);
  const std::string loc = n ? cfg_->where(n) : cfg_->file();
  scene_error("{}: {}: {}", loc, qualified(key), message);
}

namespace {
// "number in (0, 1]", "integer >= 1": the type with its accepted range, for floe keys / describe.
std::string with_bounds(const char* type, const Bounds& b) {
  const std::string range = b.describe();
  const std::string prefix = "a number";
  return range == "a finite number" ? std::string(type) : std::string(type) + range.substr(prefix.size());
}
}  // namespace

/// A TOML number as a double: an integer beyond 2^53 is rounded (toml++ refuses to convert it).
double number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::numeric_limits<double>::quiet_NaN();
}

void ConfigTable::record(std::string_view key, std::string type, std::string_view doc, std::string fallback) {
  cfg_->accept(accept_path_, std::string(key), KeyDoc{std::move(type), std::string(doc), std::move(fallback)});
  if (tbl_ && accept_path_.ends_with("[]")) cfg_->accept_in(tbl_, std::string(key));
}

std::optional<double> ConfigTable::optional_real(std::string_view key, Bounds b, std::string_view doc) {
  record(key, with_bounds("number", b), doc, "none");
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  if (!n->is_number()) fail(key, fmt::format("is {}, expected {}", type_name(*n), b.describe()));
  const double v = number_of(*n);
  if (!b.accepts(v)) fail(key, fmt::format("{} is out of range; accepted: {}", v, b.describe()));
  return v;
}

double ConfigTable::get_real(std::string_view key, double fallback, Bounds b, std::string_view doc) {
  record(key, with_bounds("number", b), doc, fmt::format("{}", fallback));  // first record wins: keeps the default
  auto v = optional_real(key, b, doc);
  return v ? *v : fallback;
}

double ConfigTable::require_real(std::string_view key, Bounds b, std::string_view doc) {
  record(key, with_bounds("number", b), doc, "required");
  auto v = optional_real(key, b, doc);
  if (!v) fail(key, fmt::format("is required ({}; {})", b.describe(), doc));
  return *v;
}

long ConfigTable::get_int(std::string_view key, long fallback, Bounds b, std::string_view doc) {
  record(key, with_bounds("integer", b), doc, fmt::format("{}", fallback));
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_integer()) fail(key, fmt::format("is {}, expected an integer, {}", type_name(*n), b.describe()));
  const long v = static_cast<long>(n->value<std::int64_t>().value());
  if (!b.accepts(static_cast<double>(v))) fail(key, fmt::format("{} is out of range; accepted: {}", v, b.describe()));
  return v;
}

bool ConfigTable::get_bool(std::string_view key, bool fallback, std::string_view doc) {
  record(key, "boolean", doc, fallback ? "true" : "false");
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_boolean()) fail(key, fmt::format("is {}, expected true or false", type_name(*n)));
  return n->value<bool>().value();
}

std::string ConfigTable::get_string(std::string_view key, std::string fallback, std::string_view doc) {
  record(key, "string", doc, fallback);
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_string()) fail(key, fmt::format("is {}, expected a string", type_name(*n)));
  return n->value<std::string>().value();
}

std::string ConfigTable::require_string(std::string_view key, std::string_view doc) {
  if (!node(key)) {
    record(key, "string", doc, "required");
    fail(key, fmt::format("is required (a string: {})", doc));
  }
  return get_string(key, "", doc);
}

std::string ConfigTable::get_choice(std::string_view key, std::string fallback,
                                    const std::vector<std::string>& accepted, std::string_view doc) {
  const std::string v = get_string(key, fallback, doc);
  for (const auto& a : accepted)
    if (a == v) return v;
  fail(key, fmt::format("'{}' is not accepted; accepted: {}", v, fmt::join(accepted, ", ")));
}

std::vector<double> ConfigTable::get_real_list(std::string_view key, std::vector<double> fallback, Bounds b,
                                               std::string_view doc) {
  record(key, "array of numbers", doc, fmt::format("{}", fmt::join(fallback, ", ")));
  const toml::node* n = node(key);
  if (!n) return fallback;
  const auto* arr = n->as_array();
  if (!arr) fail(key, fmt::format("is {}, expected an array of numbers", type_name(*n)));
  if (arr->empty()) fail(key, "is an empty array; give at least one number, or leave the key out");
  std::vector<double> out;
  for (const auto& e : *arr) {
    if (!e.is_number()) fail(key, fmt::format("has an element that is {}, expected numbers", type_name(e)));
    const double v = number_of(e);
    if (!b.accepts(v)) fail(key, fmt::format("element {} is out of range; accepted: {}", v, b.describe()));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> ConfigTable::get_string_list(std::string_view key, std::vector<std::string> fallback,
                                                      std::string_view doc) {
  record(key, "array of strings", doc, fmt::format("{}", fmt::join(fallback, ", ")));
  const toml::node* n = node(key);
  if (!n) return fallback;
  const auto* arr = n->as_array();
  if (!arr) fail(key, fmt::format("is {}, expected an array of strings", type_name(*n)));
  if (arr->empty()) fail(key, "is an empty array; give at least one string, or leave the key out");
  std::vector<std::string> out;
  for (const auto& e : *arr) {
    if (!e.is_string()) fail(key, fmt::format("has an element that is {}, expected strings", type_name(e)));
    out.push_back(e.value<std::string>().value());
    if (out.back().find_first_not_of(" \t") == std::string::npos) fail(key, "has an empty or blank string");
  }
  return out;
}

std::vector<std::vector<double>> ConfigTable::get_rows(std::string_view key, std::size_t columns, std::string_view header,
                                                       std::string_view doc) {
  record(key, fmt::format("array of [{}] rows, or a CSV file", header), doc, "none");
  const toml::node* n = node(key);
  std::vector<std::vector<double>> rows;
  if (!n) return rows;
  auto check_row = [&](const std::vector<double>& row, const std::string& where) {
    if (row.size() != columns)
      fail(key, fmt::format("{}has {} numbers, expected {}: [{}]", where, row.size(), columns, header));
    for (double v : row)
      if (!std::isfinite(v)) fail(key, fmt::format("{}has a number that is not finite", where));
  };
  if (const auto* path = n->as_string()) {
    // CSV: numbers separated by commas (spaces around them allowed), one row a line.
    const std::string file = path->get();
    std::istringstream in(cfg_->attachment(file, fmt::format("{}: {}", cfg_->where(n), qualified(key))));
    std::size_t line_no = 0;
    bool header_seen = false;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::vector<double> row;
      bool numeric = true;
      std::stringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) {
        const auto b = f.find_first_not_of(" \t\r"), e = f.find_last_not_of(" \t\r");
        const std::string field = b == std::string::npos ? std::string() : f.substr(b, e - b + 1);
        char* end = nullptr;
        const double v = std::strtod(field.c_str(), &end);
        if (field.empty() || end != field.c_str() + field.size()) numeric = false;
        row.push_back(v);
      }
      if (!numeric) {
        if (rows.empty() && !header_seen) {  // the column names
          header_seen = true;
          continue;
        }
        fail(key, fmt::format("{}:{}: '{}' is not a row of numbers; expected {} numbers: {}", file, line_no, line, columns,
                              header));
      }
      check_row(row, fmt::format("{}:{}: the row ", file, line_no));
      rows.push_back(std::move(row));
    }
    if (rows.empty()) fail(key, fmt::format("{} holds no rows of numbers; expected rows of {}", file, header));
    return rows;
  }
  const auto* arr = n->as_array();
  if (!arr) fail(key, fmt::format("is {}, expected an array of [{}] rows or a CSV file name", type_name(*n), header));
  if (arr->empty()) fail(key, fmt::format("is an empty array; give rows of [{}], or leave the key out", header));
  for (std::size_t r = 0; r < arr->size(); ++r) {
    const auto* row_arr = (*arr)[r].as_array();
    if (!row_arr) fail(key, fmt::format("row {} is {}, expected an array [{}]", r, type_name((*arr)[r]), header));
    std::vector<double> row;
    for (const auto& e : *row_arr) {
      if (!e.is_number()) fail(key, fmt::format("row {} has an element that is {}, expected numbers", r, type_name(e)));
      row.push_back(number_of(e));
    }
    check_row(row, fmt::format("row {} ", r));
    rows.push_back(std::move(row));
  }
  return rows;
}

Vec3 ConfigTable::get_vector(std::string_view key, int dim, Vec3 fallback, std::string_view doc) {
  record(key, fmt::format("array of {} numbers", dim), doc, "");
  if (!node(key)) return fallback;
  return require_vector(key, dim, doc);
}

Vec3 ConfigTable::require_vector(std::string_view key, int dim, std::string_view doc) {
  record(key, fmt::format("array of {} numbers", dim), doc, "required");
  const toml::node* n = node(key);
  const std::string shape = dim == 2 ? "[x, z] (2D scene)" : "[x, y, z]";
  if (!n) fail(key, fmt::format("is required: {} {}", shape, doc));
  const auto* arr = n->as_array();
  if (!arr || arr->size() != as_size(dim))
    fail(key, fmt::format("is {}, expected {} numbers {}", arr ? fmt::format("an array of {}", arr->size()) : type_name(*n),
                          dim, shape));
  double v[3] = {0, 0, 0};
  for (int i = 0; i < dim; ++i) {
    const auto& e = (*arr)[as_size(i)];
    if (!e.is_number()) fail(key, fmt::format("element {} is {}, expected a number", i, type_name(e)));
    v[i] = number_of(e);
    if (!std::isfinite(v[i])) fail(key, "elements must be finite numbers");
    // Lengths, velocities, accelerations of a laboratory or field scene: a thousand kilometres
    // or per second is beyond any; past it the derived sizes and counts overflow.
    if (std::abs(v[i]) > kLargestVectorElement)
      fail(key, fmt::format("element {} = {:.4g} is out of range; accepted: numbers of magnitude at most {:.0e}", i, v[i],
                            kLargestVectorElement));
  }
  return dim == 2 ? Vec3(v[0], 0.0, v[1]) : Vec3(v[0], v[1], v[2]);
}

ConfigTable ConfigTable::table(std::string_view key, std::string_view doc) {
  record(key, "table", doc, "");
  const toml::node* n = node(key);
  if (n && !n->is_table()) fail(key, fmt::format("is {}, expected a table [{}]", type_name(*n), join_path(path_, key)));
  return ConfigTable(cfg_, n ? n->as_table() : nullptr, join_path(path_, key), join_path(accept_path_, key));
}

std::vector<ConfigTable> ConfigTable::tables(std::string_view key, std::string_view doc) {
  record(key, "array of tables", doc, "");
  std::vector<ConfigTable> out;
  const toml::node* n = node(key);
  if (!n) return out;
  const auto* arr = n->as_array();
  if (!arr || !arr->is_array_of_tables())
    fail(key, fmt::format("is {}, expected an array of tables [[{}]]", type_name(*n), key));
  for (std::size_t i = 0; i < arr->size(); ++i)
    out.emplace_back(cfg_, (*arr)[i].as_table(), fmt::format("{}[{}]", join_path(path_, key), i),
                     join_path(accept_path_, key) + "[]");
  return out;
}

const std::string& checked_name(ConfigTable& t, std::string_view key, const std::string& name) {
  if (name.find_first_not_of(" \t") == std::string::npos) t.fail(key, "must not be empty or blank");
  for (const char c : name)
    if (c == ',' || c == '"' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      t.fail(key, fmt::format("'{}' has a character a CSV header cannot hold (a comma, a quote or a control character); "
                              "use letters, digits, '_', '-' or '.'",
                              name));
  return name;
}

}  // namespace engine
