// SPDX-License-Identifier: MIT
#include "engine/store/particle_store.hpp"

namespace engine {

void ParticleStore::set_layout(std::vector<std::string> kind_names, const std::vector<Index>& count_per_kind) {
  if (kind_names.size() != count_per_kind.size())
    throw std::logic_error("ParticleStore::set_layout: one count per kind name is needed");
  ++layout_version_;
  kind_names_ = std::move(kind_names);
  ranges_.assign(count_per_kind.size(), IndexRange{});
  Index begin = 0;
  for (std::size_t k = 0; k < count_per_kind.size(); ++k) {
    ranges_[k] = {begin, begin + count_per_kind[k]};
    begin += count_per_kind[k];
  }
  size_ = as_size(begin);
  ghosts_.assign(ranges_.size(), 0);
  for (auto& [name, col] : columns_) col->resize(size_);
}

Index ParticleStore::ghost_count() const {
  Index n = 0;
  for (const auto g : ghosts_) n += g;
  return n;
}

void ParticleStore::reassemble(const std::vector<Index>& owned, const std::vector<Index>& ghosts,
                               std::span<const Index> from) {
  if (owned.size() != ranges_.size() || ghosts.size() != ranges_.size())
    throw std::logic_error("ParticleStore::reassemble: one owned and one ghost count per kind are needed");
  ++layout_version_;
  Index begin = 0;
  for (std::size_t k = 0; k < ranges_.size(); ++k) {
    ranges_[k] = {begin, begin + owned[k] + ghosts[k]};
    begin = ranges_[k].end;
  }
  if (as_size(begin) != from.size())
    throw std::logic_error("ParticleStore::reassemble: the counts do not add up to the new particles");
  ghosts_ = ghosts;
  size_ = from.size();
  for (auto& [name, col] : columns_) col->gather(from);
}

std::size_t ParticleStore::kind_of(Index i) const {
  for (std::size_t k = 0; k < ranges_.size(); ++k)
    if (ranges_[k].contains(i)) return k;
  throw std::out_of_range("particle index outside the store");
}

void ParticleStore::permute(std::size_t begin, std::span<const Index> perm) {
  std::vector<std::uint8_t> done(perm.size(), 0);  // one byte a moved particle, shared by the columns
  for (auto& [name, col] : columns_) col->permute(begin, perm, done);
}

}  // namespace engine
