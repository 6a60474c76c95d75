// SPDX-License-Identifier: MIT
#pragma once
/// @file A small CSV writer that flushes each row (a killed run keeps every finished row); a
/// failed write or close throws WriteError naming the file and the OS error.
#include <cstdio>
#include <string>
#include <vector>

namespace engine {

class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(CsvWriter&& o) noexcept : f_(o.f_), path_(std::move(o.path_)) { o.f_ = nullptr; }
  CsvWriter& operator=(CsvWriter&& o) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  bool is_open() const { return f_ != nullptr; }
  void row(const std::vector<double>& values);
  void close();  ///< closes and checks (a close can fail on a full disk)

 private:
  void put(const std::string& text);
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace engine
