// SPDX-License-Identifier: MIT
#include "engine/parallel/communicator.hpp"

namespace engine {

std::vector<std::optional<std::string>> gather_texts(const Communicator& comm, const std::optional<std::string>& mine) {
  if (comm.ranks() == 1) return {mine};
  // Each rank's text as one double per character, behind its length or -1 (no text).
  std::vector<double> packed{mine ? static_cast<double>(mine->size()) : -1.0};
  if (mine)
    for (unsigned char c : *mine) packed.push_back(c);
  const std::vector<double> all = comm.gather(packed);
  std::vector<std::optional<std::string>> texts;
  for (std::size_t at = 0; at < all.size();) {
    const double n = all[at++];
    if (n < 0) {
      texts.emplace_back();
      continue;
    }
    std::string text;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) text.push_back(static_cast<char>(all[at + i]));
    at += static_cast<std::size_t>(n);
    texts.emplace_back(std::move(text));
  }
  return texts;
}

std::optional<RankFailure> first_failure(const Communicator& comm, const std::optional<std::string>& mine) {
  const auto texts = gather_texts(comm, mine);
  for (std::size_t r = 0; r < texts.size(); ++r)
    if (texts[r]) return RankFailure{static_cast<int>(r), *texts[r]};
  return std::nullopt;
}

}  // namespace engine
