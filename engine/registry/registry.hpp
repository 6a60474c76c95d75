// SPDX-License-Identifier: MIT
#pragma once
/// @file Name -> factory map of the systems a scene can use.
///
/// systems/register_builtin.cpp adds every built-in system with one line:
/// @code registry.add<systems::mps::CorrectedPressureGradient>("corrected first-order gradient, Eq. 18"); @endcode
/// A system class provides `kName`, `kPhase` and a constructor taking `SystemArgs&`.
#include "engine/scene/config.hpp"
#include "engine/scene/primitive.hpp"
#include "engine/store/body_store.hpp"
#include "engine/system/system.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

namespace engine {

class SystemRegistry;
struct SceneDescription;

/// What a system's constructor gets: its own parameter table, the whole scene (for shared keys
/// such as [fluid] density), the scene facts and the registry (for composite systems).
struct SystemArgs {
  ConfigTable& params;
  ConfigTable& root;
  const SceneInfo& scene;
  const SceneDescription& description;
  const SystemRegistry& registry;
};

class SystemRegistry {
 public:
  using Factory = std::function<std::unique_ptr<System>(SystemArgs&)>;
  /// Chooses the systems for a scene that does not list them (`systems = [...]`).
  using Pipeline = std::function<std::vector<std::string>(const SceneDescription&)>;

  template <class S>
  void add(std::string doc) {
    add(std::string(S::kName), S::kPhase, std::move(doc),
        [](SystemArgs& a) -> std::unique_ptr<System> { return std::make_unique<S>(a); });
  }
  void add(std::string name, Phase phase, std::string doc, Factory f);

  /// A plugin's own registry (the floe primitive's shapes: systems/scene/floe_shape.hpp): one
  /// object of type T per system registry, made on first use; the engine does not look inside.
  template <class T>
  T& extension() {
    auto& slot = extensions_[std::type_index(typeid(T))];
    if (!slot) slot = std::make_shared<T>();
    return *std::static_pointer_cast<T>(slot);
  }
  /// The extension of type T, or null when nothing was registered in it.
  template <class T>
  const T* find_extension() const {
    const auto it = extensions_.find(std::type_index(typeid(T)));
    return it == extensions_.end() ? nullptr : std::static_pointer_cast<const T>(it->second).get();
  }

  /// Scene primitives (engine/scene/primitive.hpp): a class with `kName` (its table, e.g.
  /// "tank" for [[tank]]) and a default constructor. Read and built in registration order.
  using PrimitiveFactory = std::function<std::shared_ptr<ScenePrimitive>()>;
  template <class P>
  void add_primitive(std::string doc) {
    add_primitive(std::string(P::kName), std::move(doc), [] { return std::make_shared<P>(); });
  }
  void add_primitive(std::string name, std::string doc, PrimitiveFactory f);
  struct PrimitiveEntry {
    std::string name, doc;
    PrimitiveFactory factory;
  };
  const std::vector<PrimitiveEntry>& primitives() const { return primitives_; }

  /// The particle kinds, by name in the order of their numbers (engine/store/particle_kind.hpp):
  /// the store keeps one contiguous range per kind, in this order.
  void set_particle_kinds(std::vector<std::string> names) { kinds_ = std::move(names); }
  const std::vector<std::string>& particle_kinds() const { return kinds_; }

  /// Body loads (engine/store/body_store.hpp): a force and torque per body that one kind of
  /// interaction computes, `column` the prefix of its bodies.csv columns ("fh" -> fhx, fhy, fhz).
  /// Every scene's bodies carry every registered load (zero where no system of the scene writes
  /// it), so the output columns are the same for every scene.
  void add_body_load(std::string name, std::string column, std::string doc);
  const std::vector<LoadChannel>& body_loads() const { return loads_; }
  void set_pipeline(std::string name, Pipeline p, std::string doc);

  bool contains(const std::string& name) const;
  /// Throws SceneError naming `where` and the nearest registered names if `name` is unknown.
  std::unique_ptr<System> create(const std::string& name, SystemArgs& args, const std::string& where) const;
  std::vector<std::string> pipeline(const std::string& name, const SceneDescription& d, const std::string& where) const;
  std::vector<std::string> pipeline_names() const;

  struct Entry {
    std::string name;
    Phase phase;
    std::string doc;
    Factory factory;
  };
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
  std::map<std::type_index, std::shared_ptr<void>> extensions_;
  std::vector<PrimitiveEntry> primitives_;
  std::vector<std::string> kinds_;
  std::vector<LoadChannel> loads_;
  std::vector<std::tuple<std::string, Pipeline, std::string>> pipelines_;
};

}  // namespace engine
