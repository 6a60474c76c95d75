// SPDX-License-Identifier: MIT
#include "engine/io/csv_writer.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace engine {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write '" + path + "'");
  for (std::size_t i = 0; i < header.size(); ++i) fmt::print(f_, "{}{}", i ? "," : "", header[i]);
  fmt::print(f_, "\n");
  std::fflush(f_);
}

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);
}

CsvWriter& CsvWriter::operator=(CsvWriter&& o) noexcept {
  if (this != &o) {
    if (f_) std::fclose(f_);
    f_ = o.f_;
    o.f_ = nullptr;
  }
  return *this;
}

void CsvWriter::row(const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) fmt::print(f_, "{}{:.10g}", i ? "," : "", values[i]);
  fmt::print(f_, "\n");
  std::fflush(f_);
}

}  // namespace engine
