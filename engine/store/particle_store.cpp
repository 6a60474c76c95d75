// SPDX-License-Identifier: MIT
#include "engine/store/particle_store.hpp"

namespace engine {

void ParticleStore::set_layout(const std::array<Index, kParticleKindCount>& count_per_kind) {
  Index begin = 0;
  for (std::size_t k = 0; k < kParticleKindCount; ++k) {
    ranges_[k] = {begin, begin + count_per_kind[k]};
    begin += count_per_kind[k];
  }
  size_ = as_size(begin);
  for (auto& [name, col] : columns_) col->resize(size_);
}

ParticleKind ParticleStore::kind_of(Index i) const {
  for (std::size_t k = 0; k < kParticleKindCount; ++k)
    if (ranges_[k].contains(i)) return static_cast<ParticleKind>(k);
  throw std::out_of_range("particle index outside the store");
}

void ParticleStore::permute(std::size_t begin, std::span<const Index> perm) {
  std::vector<std::uint8_t> done(perm.size(), 0);  // one byte a moved particle, shared by the columns
  for (auto& [name, col] : columns_) col->permute(begin, perm, done);
}

}  // namespace engine
