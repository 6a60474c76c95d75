// SPDX-License-Identifier: MIT
#pragma once
/// @file The digest of a checkpoint: four lanes over 8-byte words, each with xxHash64's round.
///
/// A checkpoint at the paper's 2 mm is ~230 MB, digested twice on writing and twice on reading.
/// FNV-1a (engine/io/fnv1a.hpp) takes one multiply per byte on one dependency chain, 0.26 s a
/// pass there; four independent lanes over 8-byte words take two multiplies per 32 bytes a lane
/// (one of them off the chain), ~20x less. The round is xxHash64's (Y. Collet): lane = rotl(lane
/// + word * P2, 31) * P1. The word is multiplied before it goes in: with an XOR-then-multiply
/// round, tried first, a flip of bit 63 in one word and of bit 22 in the next cancelled
/// (Output.checkpoint_digest_* found it). The lanes, the length and the bytes that do not fill a
/// 32-byte block end in FNV-1a. It detects damage (a truncated, overwritten or bit-flipped file),
/// as FNV-1a does; neither is a cryptographic hash. The result does not depend on how the bytes
/// are split between calls.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "engine/io/fnv1a.hpp"

namespace engine {

class WordDigest {
 public:
  void add(const void* data, std::size_t size) {
    if (size == 0) return;  // an empty entry may come as a null pointer, which memcpy must not see
    const auto* p = static_cast<const unsigned char*>(data);
    length_ += size;
    if (held_ > 0) {  // fill the block a previous call left open
      const std::size_t take = size < kBlock - held_ ? size : kBlock - held_;
      std::memcpy(block_ + held_, p, take);
      held_ += take, p += take, size -= take;
      if (held_ < kBlock) return;
      mix(block_), held_ = 0;
    }
    for (; size >= kBlock; p += kBlock, size -= kBlock) mix(p);
    std::memcpy(block_, p, size);
    held_ = size;
  }
  std::uint64_t value() const {
    Fnv1a end;
    end.add(lane_, sizeof(lane_));
    end.add(&length_, sizeof(length_));
    end.add(block_, held_);
    return end.value;
  }

 private:
  static constexpr std::size_t kBlock = 32;
  static constexpr std::uint64_t kP1 = 0x9E3779B185EBCA87ULL, kP2 = 0xC2B2AE3D27D4EB4FULL;  // xxHash64's
  void mix(const unsigned char* p) {
    for (int k = 0; k < 4; ++k) {
      std::uint64_t word;
      std::memcpy(&word, p + 8 * k, 8);
      lane_[k] = std::rotl(lane_[k] + word * kP2, 31) * kP1;
    }
  }
  std::uint64_t lane_[4] = {1469598103934665603ULL, 0x9e3779b97f4a7c15ULL, 0xc2b2ae3d27d4eb4fULL, 0x165667b19e3779f9ULL};
  std::uint64_t length_ = 0;
  unsigned char block_[kBlock] = {};
  std::size_t held_ = 0;
};

}  // namespace engine
