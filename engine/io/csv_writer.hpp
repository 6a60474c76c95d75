// SPDX-License-Identifier: MIT
#pragma once
/// @file A small CSV writer that flushes each row (a killed run keeps every finished row).
#include <cstdio>
#include <string>
#include <vector>

namespace engine {

class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(CsvWriter&& o) noexcept : f_(o.f_) { o.f_ = nullptr; }
  CsvWriter& operator=(CsvWriter&& o) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  bool is_open() const { return f_ != nullptr; }
  void row(const std::vector<double>& values);

 private:
  std::FILE* f_ = nullptr;
};

}  // namespace engine
