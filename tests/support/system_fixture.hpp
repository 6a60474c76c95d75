// SPDX-License-Identifier: MIT
#pragma once
/// @file One system on a hand-made store, without a scene file: lay out a few particles and
/// bodies, create a registered system from the TOML text of its own parameter table, run it.
///
///   floe_test::SystemFixture f(3, 0.01);
///   auto& floe = f.add_floe("F", Vec3(0, 0, 0.1), 2.0);
///   f.add("observe/drift", R"(name = "drift_m")");
///   floe.com.x() += 0.05;
///   f.run(0.1);
///   CHECK(f.observable("drift_m") == 0.05);
///
/// Systems run once each per run(), in the order added, with the contexts and the columns and
/// resources the engine would give them (every declared one created before setup()).
#include "engine/run/simulation.hpp"
#include "engine/scene/scene.hpp"
#include "systems/components/particle_kind.hpp"

#include <memory>
#include <string>
#include <vector>

namespace floe_test {

struct FixtureParticle {
  engine::Vec3 r = engine::Vec3::Zero(), u = engine::Vec3::Zero();
  systems::ParticleKind kind = systems::ParticleKind::Fluid;
  engine::Index body = -1;
  engine::Vec3 offset = engine::Vec3::Zero();  ///< in the body frame (floes)
};

class SystemFixture {
 public:
  /// `scene_keys`: TOML the systems read from the scene's root ([fluid], [material.x], ...).
  SystemFixture(int dimension, double spacing, const std::string& scene_keys = "",
                engine::Vec3 gravity = engine::Vec3(0, 0, -9.81));
  ~SystemFixture();

  /// A free floe: a body record after the others and its scene::Floe (label, centre; a cuboid
  /// `size` for systems that ask for the shape) in the description.
  engine::Body& add_floe(const std::string& label, const engine::Vec3& centre, double mass,
                         const engine::Vec3& size = engine::Vec3::Constant(0.03));
  /// Lays the particles out kind by kind (as the scene builder does) and fills the core columns.
  void set_particles(const std::vector<FixtureParticle>& particles);
  /// Creates the registered system `name` with `params` (the TOML body of its table; for an
  /// observer, its [[observable]] keys without `type`). Refuses an unknown key, as a scene does.
  engine::System& add(const std::string& name, const std::string& params = "");
  /// Runs every added system once, in order, with the clock at `time` (setup() before the first).
  void run(double time);
  /// An observable's value (throws if it was never set).
  double observable(const std::string& name) const;

  engine::ParticleStore& store() { return store_; }
  engine::ResourceStore& resources() { return resources_; }
  engine::BodyStore& bodies() { return resources_.get<engine::BodyStore>(); }
  engine::SceneDescription& description() { return desc_; }

 private:
  struct Added;
  engine::ParticleStore store_;
  engine::ResourceStore resources_;
  engine::SceneDescription desc_;
  engine::Diagnostics diagnostics_;
  std::vector<std::unique_ptr<Added>> systems_;
  bool setup_done_ = false;
};

}  // namespace floe_test
