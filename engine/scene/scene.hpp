// SPDX-License-Identifier: MIT
#pragma once
/// @file The scene: what the top level of a scene file describes, and building its particles.
///
/// The engine reads the keys every scene shares (dimension, spacing, time span, domain, gravity,
/// geometry, output) and fills the particle store on one lattice of spacing l0. Physics keys
/// ([fluid], [time], [system."…"]) are read by the systems that need them.
#include "engine/ensemble/ensemble_spec.hpp"
#include "engine/scene/config.hpp"
#include "engine/scene/primitive.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/particle_store.hpp"
#include "engine/system/system.hpp"

#include <memory>
#include <string>
#include <vector>

namespace engine {

/// One `[[observable]]` entry; its other keys belong to the system `observe/<type>`.
struct ObservableSpec {
  std::string type, name;
  ConfigTable table;
};

struct OutputSpec {
  double every = 0.0;           ///< simulated seconds between observables rows
  double snapshot_every = 0.0;  ///< simulated seconds between HDF5 snapshots (default: every)
  bool snapshots = true;
  long diagnostics_every = 1;  ///< steps between diagnostics rows
  double checkpoint_every = 0.0;  ///< simulated seconds between checkpoints (0: none but the last)
};

struct SceneDescription {
  SceneInfo info;
  std::shared_ptr<SceneConfig> config;
  double end_time = 0.0;
  std::string solver;                 ///< a registered pipeline name
  std::vector<std::string> systems;   ///< explicit system list (overrides the pipeline)
  /// The geometry: one object per registered primitive, in registration order (tanks, floes,
  /// ...: systems/scene/), each holding what its tables gave.
  std::vector<std::shared_ptr<ScenePrimitive>> primitives;
  /// One entry per body record, in body order, as the primitives built them: what it is (for
  /// messages: "floe 'A1'") and the name of its [material.<name>] table ("" when none is given).
  struct BodyEntry {
    std::string what, material;
  };
  std::vector<BodyEntry> bodies;
  std::vector<ObservableSpec> observables;
  OutputSpec output;
  EnsembleSpec ensemble;  ///< what `floe ensemble` varies (a plain run ignores it)
  /// Rounded lattice extents the builder used, for `floe check` (one line per object).
  std::vector<std::string> notes;
  /// The resource estimate, from the lattice counts alone (before any particle is built).
  struct Estimate {
    double particles = 0.0;
    double bytes = 0.0;          ///< particles x kEstimatedBytesPerParticle
    double machine_bytes = 0.0;  ///< physical memory of this machine (0: unknown)
  } estimate;
  /// Peak memory per particle the estimate assumes: the 3D paper case measured 1.4 kB (l0 = 5 mm)
  /// and 1.7 kB (2 mm) per particle (bench/README.md); 2D needs less.
  static constexpr double kEstimatedBytesPerParticle = 2048.0;
  /// The primitive of type P, or null when the registry has none.
  template <class P>
  P* find() const {
    for (const auto& p : primitives)
      if (auto* q = dynamic_cast<P*>(p.get())) return q;
    return nullptr;
  }
};

class SystemRegistry;

/// Reads the engine-level keys of a scene (the root ConfigTable must outlive the description),
/// and the geometry through the registry's primitives.
SceneDescription read_scene(std::shared_ptr<SceneConfig> cfg, ConfigTable& root, const SystemRegistry& registry);

/// Builds particles and bodies through the primitives; checks that everything (including moving
/// solids over their whole trajectory) stays inside the domain. Declares the core components.
/// `kinds`: the names of the particle kinds the systems declare (SystemRegistry::particle_kinds).
void build_particles(SceneDescription& d, ParticleStore& store, BodyStore& bodies, const std::vector<std::string>& kinds);

}  // namespace engine
