// SPDX-License-Identifier: MIT
#include "engine/io/summary_reader.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace engine {

RunSummary read_run_summary(const std::string& path) {
  RunSummary m;
  std::ifstream in(path, std::ios::binary);
  if (!in) return m;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  if (auto p = s.find("\"status\": \""); p != std::string::npos) {
    p += 11;
    m.status = s.substr(p, s.find('"', p) - p);
  }
  // A flat object {"name": number, ...} of the summary, as (name, text of the value) pairs.
  auto object = [&](const std::string& name) {
    std::vector<std::pair<std::string, std::string>> items;
    const std::string opening = "\"" + name + "\": {";
    const auto p = s.find(opening);
    if (p == std::string::npos) return items;
    const auto end = s.find('}', p);
    std::stringstream body(s.substr(p + opening.size(), end - p - opening.size()));
    for (std::string item; std::getline(body, item, ',');) {
      const auto q0 = item.find('"'), q1 = item.find('"', q0 + 1), colon = item.find(':', q1);
      if (q0 == std::string::npos || q1 == std::string::npos || colon == std::string::npos) continue;
      items.emplace_back(item.substr(q0 + 1, q1 - q0 - 1), item.substr(colon + 1));
    }
    return items;
  };
  for (const auto& [name, value] : object("particles")) m.particles.emplace_back(name, std::strtol(value.c_str(), nullptr, 10));
  for (const auto& [name, value] : object("observables"))
    m.observables.emplace_back(name, value.find("null") == std::string::npos ? std::strtod(value.c_str(), nullptr)
                                                                              : std::numeric_limits<double>::quiet_NaN());
  return m;
}

}  // namespace engine
