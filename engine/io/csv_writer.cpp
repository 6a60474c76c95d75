// SPDX-License-Identifier: MIT
#include "engine/io/csv_writer.hpp"

#include "engine/io/output_manifest.hpp"
#include "engine/io/write_check.hpp"

#include <fmt/format.h>

#include <cerrno>

namespace engine {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header) : path_(path) {
  record_output(path);
  errno = 0;
  f_ = std::fopen(path.c_str(), "w");
  check_write(f_ != nullptr, path_, "opening for writing");
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) line += (i ? "," : "") + header[i];
  put(line + "\n");
}

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);  // close() reports errors; a destructor during unwinding cannot
}

void CsvWriter::put(const std::string& text) {
  // Written and flushed whole, each time: a killed run keeps every finished row, and a full
  // disk is met at the row that did not fit, not at close.
  errno = 0;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f_) == text.size() && std::fflush(f_) == 0;
  check_write(ok, path_, "writing a row");
  bytes_ += static_cast<long>(text.size());
  digest_.add(text.data(), text.size());
}

CsvWriter CsvWriter::resume(const std::string& path, long bytes, std::uint64_t digest) {
  verify_prefix(path, bytes, digest);
  cut_back_to(path, bytes);
  CsvWriter w;
  w.path_ = path;
  w.f_ = std::fopen(path.c_str(), "a");
  check_write(w.f_ != nullptr, path, "opening for appending");
  w.bytes_ = bytes;
  w.digest_.value = digest;
  return w;
}

void CsvWriter::close() {
  if (!f_) return;
  errno = 0;
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  check_write(ok, path_, "closing");
}

CsvWriter& CsvWriter::operator=(CsvWriter&& o) noexcept {
  if (this != &o) {
    if (f_) std::fclose(f_);
    f_ = o.f_;
    path_ = std::move(o.path_);
    bytes_ = o.bytes_;
    digest_ = o.digest_;
    o.f_ = nullptr;
  }
  return *this;
}

void CsvWriter::row(const std::vector<double>& values) {
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) line += fmt::format("{}{:.10g}", i ? "," : "", values[i]);
  put(line + "\n");
}

}  // namespace engine
