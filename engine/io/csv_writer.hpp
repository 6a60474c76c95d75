// SPDX-License-Identifier: MIT
#pragma once
/// @file A small CSV writer that flushes each row (a killed run keeps every finished row); a
/// failed write or close throws WriteError naming the file and the OS error.
#include "engine/io/fnv1a.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace engine {

class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  ~CsvWriter();
  /// Continues a file a checkpoint recorded at `bytes` bytes: rows written after that are cut
  /// off (they will be written again), then rows are appended. Throws CheckpointError if the
  /// file is missing or shorter.
  static CsvWriter resume(const std::string& path, long bytes, std::uint64_t digest);
  CsvWriter(CsvWriter&& o) noexcept : f_(o.f_), path_(std::move(o.path_)), bytes_(o.bytes_), digest_(o.digest_) { o.f_ = nullptr; }
  CsvWriter& operator=(CsvWriter&& o) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  bool is_open() const { return f_ != nullptr; }
  void row(const std::vector<double>& values);
  void close();  ///< closes and checks (a close can fail on a full disk)
  long bytes() const { return bytes_; }  ///< the file's length so far
  std::uint64_t digest() const { return digest_.value; }  ///< FNV-1a of those bytes (verify_prefix)

 private:
  void put(const std::string& text);
  std::FILE* f_ = nullptr;
  std::string path_;
  long bytes_ = 0;
  Fnv1a digest_;
};

}  // namespace engine
