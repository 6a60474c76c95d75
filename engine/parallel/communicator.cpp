// SPDX-License-Identifier: MIT
#include "engine/parallel/communicator.hpp"

namespace engine {

std::optional<RankFailure> first_failure(const Communicator& comm, const std::optional<std::string>& mine) {
  if (comm.ranks() == 1) return mine ? std::optional<RankFailure>(RankFailure{0, *mine}) : std::nullopt;
  // Each rank's message as one double per character, behind a -1 (no failure) or its length.
  std::vector<double> packed{mine ? static_cast<double>(mine->size()) : -1.0};
  if (mine)
    for (unsigned char c : *mine) packed.push_back(c);
  const std::vector<double> all = comm.gather(packed);
  for (std::size_t at = 0, r = 0; at < all.size(); ++r) {
    const double n = all[at++];
    if (n < 0) continue;
    std::string text;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) text.push_back(static_cast<char>(all[at + i]));
    return RankFailure{static_cast<int>(r), text};
  }
  return std::nullopt;
}

}  // namespace engine
