// SPDX-License-Identifier: MIT
#include "engine/registry/registry.hpp"

#include <fmt/ranges.h>

namespace engine {

void SystemRegistry::add(std::string name, Phase phase, std::string doc, Factory f) {
  if (contains(name)) throw std::logic_error("system '" + name + "' registered twice");
  entries_.push_back({std::move(name), phase, std::move(doc), std::move(f)});
}

void SystemRegistry::set_pipeline(std::string name, Pipeline p, std::string doc) {
  pipelines_.emplace_back(std::move(name), std::move(p), std::move(doc));
}

bool SystemRegistry::contains(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.name == name) return true;
  return false;
}

std::unique_ptr<System> SystemRegistry::create(const std::string& name, SystemArgs& args,
                                               const std::string& where) const {
  for (const auto& e : entries_)
    if (e.name == name) return e.factory(args);
  std::vector<std::string> close;
  const auto slash = name.find('/');
  for (const auto& e : entries_)
    if (slash != std::string::npos && e.name.compare(0, slash, name, 0, slash) == 0) close.push_back(e.name);
  if (close.empty())
    for (const auto& e : entries_) close.push_back(e.name);
  scene_error("{}: unknown system '{}'; registered systems{}: {}", where, name,
              slash != std::string::npos ? " in that family" : "", fmt::join(close, ", "));
}

std::vector<std::string> SystemRegistry::pipeline(const std::string& name, const SceneDescription& d,
                                                  const std::string& where) const {
  for (const auto& [n, p, doc] : pipelines_)
    if (n == name) return p(d);
  scene_error("{}: unknown solver '{}'; accepted: {}", where, name, fmt::join(pipeline_names(), ", "));
}

void SystemRegistry::add_primitive(std::string name, std::string doc, PrimitiveFactory f) {
  for (const auto& e : primitives_)
    if (e.name == name) throw std::logic_error("scene primitive '" + name + "' registered twice");
  primitives_.push_back({std::move(name), std::move(doc), std::move(f)});
}

void SystemRegistry::add_body_load(std::string name, std::string column, std::string doc) {
  for (const auto& e : loads_)
    if (e.name == name || e.column == column) throw std::logic_error("body load '" + name + "' registered twice");
  loads_.push_back({std::move(name), std::move(column), std::move(doc)});
}

std::vector<std::string> SystemRegistry::pipeline_names() const {
  std::vector<std::string> out;
  for (const auto& [n, p, doc] : pipelines_) out.push_back(n);
  return out;
}

}  // namespace engine
