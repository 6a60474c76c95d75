// SPDX-License-Identifier: MIT
#pragma once
/// @file The scene: what the top level of a scene file describes, and building its particles.
///
/// The engine reads the keys every scene shares (dimension, spacing, time span, domain, gravity,
/// geometry, output) and fills the particle store on one lattice of spacing l0. Physics keys
/// ([fluid], [time], [system."…"]) are read by the systems that need them.
#include "engine/ensemble/ensemble_spec.hpp"
#include "engine/scene/config.hpp"
#include "engine/scene/floe_shape.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/particle_store.hpp"
#include "engine/system/system.hpp"

#include <memory>
#include <string>
#include <vector>

namespace engine {

/// A box of fluid particles on the lattice (particles at min + (i + 1/2) l0).
struct FluidBlock {
  Vec3 min, max, velocity = Vec3::Zero();
};

/// An open or closed box of boundary layers around an interior; one wall layer touches the
/// interior, dummy layers lie behind it (paper §4.3).
struct Tank {
  std::string label;
  Vec3 min, max;  ///< interior
  int wall_layers = 1, dummy_layers = 2;
  bool open_top = true;
  std::string material;  ///< name of a [material.<name>] table (needed when floes touch it)
};

/// A solid box (obstacle, gate): its outer layer is wall, its inside dummy; it may move with a
/// prescribed velocity.
struct SolidBox {
  std::string label;
  Vec3 min, max;
  int min_layers = 3;
  Vec3 velocity = Vec3::Zero();
  double motion_start = 0.0, motion_end = 0.0;
  MotionHistory history;  ///< velocity_history / position_history (then velocity is zero)
  std::string material;  ///< name of a [material.<name>] table (needed when floes touch it)
};

/// A free rigid body (an ice floe): its shape's particles on the lattice of its own frame, the
/// shell floe-wall particles and the inside floe-inner particles (paper Fig. 5). Its mass comes
/// from `density` or `mass`; its inertia tensor from its particles (see build_particles).
struct FloeBox {
  std::string label, material;
  std::string shape_name = "cuboid";       ///< the `shape` key: a registered FloeShape
  std::shared_ptr<const FloeShape> shape;  ///< its size keys, read from the floe's table
  Vec3 centre = Vec3::Zero();
  Vec3 rotation_deg = Vec3::Zero();  ///< about x, then y, then z (fixed axes) [degrees]
  double density = 0.0, mass = 0.0;  ///< one of them is given
  Vec3 velocity = Vec3::Zero(), angular_velocity = Vec3::Zero();
  bool fixed = false;           ///< held in place: it feels the fluid but does not move
  bool from_array = false;      ///< declared by a [[floe_array]] (else a [[floe]])
  std::size_t table_index = 0;  ///< which one, for messages
};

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
  std::vector<FluidBlock> fluid_blocks;
  std::vector<Tank> tanks;
  std::vector<SolidBox> solid_boxes;
  std::vector<FloeBox> floes;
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
  bool has_moving_solids() const;
  bool has_floes() const { return !floes.empty(); }
};

class SystemRegistry;

/// Reads the engine-level keys of a scene (the root ConfigTable must outlive the description);
/// floe shapes come from the registry.
SceneDescription read_scene(std::shared_ptr<SceneConfig> cfg, ConfigTable& root, const SystemRegistry& registry);

/// Builds particles and bodies; checks that everything (including moving solids over their whole
/// trajectory) stays inside the domain. Declares the core components.
void build_particles(SceneDescription& d, ParticleStore& store, BodyStore& bodies);

}  // namespace engine
