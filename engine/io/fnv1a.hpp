// SPDX-License-Identifier: MIT
#pragma once
/// @file FNV-1a (64 bit): the digest of a checkpoint's contents and of the bytes a run wrote to
/// each of its tables, so that a resume can prove a file still starts with what the run wrote.
#include <cstddef>
#include <cstdint>

namespace engine {

struct Fnv1a {
  std::uint64_t value = 1469598103934665603ULL;
  void add(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) value = (value ^ p[i]) * 1099511628211ULL;
  }
};

}  // namespace engine
