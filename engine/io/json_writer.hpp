// SPDX-License-Identifier: MIT
#pragma once
/// @file A small JSON writer for summary.json: members in the order written, objects and arrays
/// nested; an object or array opened `inline` is written on one line ({"fluid": 810, ...}),
/// the others one member a line, indented by two spaces a level. Strings are escaped;
/// a number that is not finite is written as null.
#include <fmt/format.h>

#include <cmath>
#include <type_traits>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

class JsonWriter {
 public:
  JsonWriter() { open('{', false); }

  JsonWriter& object(std::string_view key, bool one_line = false) { return key_then(key).open('{', one_line); }
  JsonWriter& array(std::string_view key, bool one_line = false) { return key_then(key).open('[', one_line); }
  /// An object as the next element of the array being written.
  JsonWriter& element_object(bool one_line = true) { return next().open('{', one_line); }
  JsonWriter& close() {
    const Level l = levels_.back();
    levels_.pop_back();
    if (!l.one_line && l.count > 0) out_ += '\n', out_.append(2 * levels_.size(), ' ');  // as in next()
    out_ += l.bracket == '{' ? '}' : ']';
    return *this;
  }

  JsonWriter& field(std::string_view key, std::string_view text) { return key_then(key).raw(quoted(text)); }
  JsonWriter& field(std::string_view key, const char* text) { return field(key, std::string_view(text)); }
  JsonWriter& field(std::string_view key, const std::string& text) { return field(key, std::string_view(text)); }
  JsonWriter& field(std::string_view key, double v) { return key_then(key).raw(number(v)); }
  template <class Int>
    requires std::is_integral_v<Int>
  JsonWriter& field(std::string_view key, Int v) {
    return key_then(key).raw(fmt::format("{}", v));
  }

  /// A number or a string as the next element of the array being written.
  JsonWriter& element(double v) { return next().raw(number(v)); }
  JsonWriter& element(std::string_view text) { return next().raw(quoted(text)); }

  /// The document, closed.
  std::string finish() {
    while (!levels_.empty()) close();
    return out_ + "\n";
  }

  static std::string quoted(std::string_view s) {
    std::string o = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') o += '\\', o += c;
      else if (c == '\n') o += "\\n";
      else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
      else o += c;
    }
    return o + "\"";
  }
  static std::string number(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : "null"; }

 private:
  struct Level {
    char bracket;
    bool one_line;
    int count = 0;
  };
  JsonWriter& open(char bracket, bool one_line) {
    out_ += bracket;
    levels_.push_back({bracket, one_line || (!levels_.empty() && levels_.back().one_line)});
    return *this;
  }
  JsonWriter& next() {
    Level& l = levels_.back();
    if (l.count++ > 0) out_ += ",";
    if (l.one_line) {
      if (l.count > 1) out_ += " ";
    } else {
      out_ += '\n', out_.append(2 * levels_.size(), ' ');  // not "\n" + std::string(...): g++ 12's -Wrestrict misfires there
    }
    return *this;
  }
  JsonWriter& key_then(std::string_view key) {
    next();
    out_ += quoted(key) + ": ";
    return *this;
  }
  JsonWriter& raw(const std::string& text) {
    out_ += text;
    return *this;
  }
  std::string out_;
  std::vector<Level> levels_;
};

}  // namespace engine
