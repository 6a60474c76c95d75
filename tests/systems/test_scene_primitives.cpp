// SPDX-License-Identifier: MIT
// Scene primitives are plugins: a new piece of geometry is one class and one registration line,
// and the engine's build (solids first, the fill last) treats it like the built-in ones.
#include "engine/run/simulation.hpp"
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"
#include "engine/store/core_components.hpp"
#include "engine/registry/registry.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/register_builtin.hpp"
#include "systems/scene/floe.hpp"
#include "systems/scene/lattice.hpp"
#include "systems/scene/tank.hpp"

#include <doctest/doctest.h>

#include <cmath>

using engine::Vec3;
using systems::ParticleKind;

namespace {

/// `[[pillar]]`: a fixed vertical column standing on the bed (a bridge pier): wall shell, dummy
/// inside, and an obstacle the fluid leaves room for. Written the way a user would add one.
class Pillars final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "pillar";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) override {
    for (auto& t : root.tables("pillar", "vertical columns (test)")) {
      Box b;
      b.min = t.require_vector("min", d.info.dimension, "lower corner [m]");
      b.max = t.require_vector("max", d.info.dimension, "upper corner [m]");
      systems::scene::check_box(t, b.min, b.max, d.info.dimension);
      boxes_.push_back(b);
    }
  }
  double particle_count(const engine::SceneInfo& s) const override {
    double n = 0.0;
    for (const auto& b : boxes_) n += systems::scene::box_cells(b.min, b.max, s.spacing, s.dimension);
    return n;
  }
  void build(engine::SceneLayout& layout) override {
    const int dim = layout.description.info.dimension;
    const double l0 = layout.description.info.spacing;
    auto tables = layout.root.tables("pillar", "");
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      engine::Body body;
      body.label = "pillar" + std::to_string(i);
      const engine::Index id = layout.add_body(std::move(body), "pillar '" + std::to_string(i) + "'");
      const auto n = systems::scene::lattice_counts(tables[i], "max", boxes_[i].max - boxes_[i].min, l0, dim, 3);
      Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
      for (long a = 0; a < n[0]; ++a)
        for (long j = 0; j < n[1]; ++j)
          for (long m = 0; m < n[2]; ++m) {
            const Vec3 r = systems::scene::lattice_point(boxes_[i].min, a, j, m, l0, dim);
            const bool shell = systems::scene::on_lattice_surface(a, j, m, n, dim);
            layout.solid.push_back({r, Vec3::Zero(), shell ? ParticleKind::Wall : ParticleKind::Dummy, id});
            lo = lo.cwiseMin(r), hi = hi.cwiseMax(r);
          }
      layout.obstacles.push_back(systems::scene::box_obstacle("pillar", lo, hi, l0, dim));
    }
  }

 private:
  struct Box {
    Vec3 min, max;
  };
  std::vector<Box> boxes_;
};

constexpr const char* kPillarScene = R"(dimension = 2
spacing = 0.01
end_time = 0.01
[domain]
min = [-0.05, -0.05]
max = [0.25, 0.3]
[time]
max_velocity = 1.0
[[tank]]
min = [0.0, 0.0]
max = [0.2, 0.2]
[[fluid_block]]
min = [0.0, 0.0]
max = [0.2, 0.1]
[[pillar]]
min = [0.08, 0.0]
max = [0.12, 0.15]
)";

}  // namespace

TEST_CASE("ScenePrimitives.a_registered_pillar_is_built_as_a_solid_and_the_fluid_leaves_room_for_it") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  registry.add_primitive<Pillars>("a vertical column (test)");
  auto sim = engine::Simulation::from_string(kPillarScene, "pillar.toml", {}, registry, {});
  auto& store = sim->store();
  // 4 x 15 pillar particles: shell (2 columns of 15, 2 x 2 caps) wall, the 2 x 13 inside dummy.
  const auto& bodies = sim->resources().get<engine::BodyStore>().bodies;
  REQUIRE(bodies.size() == 2);  // the tank, then the pillar (registration order)
  CHECK(bodies[1].label == "pillar0");
  CHECK(bodies[1].particles.size() == 4 * 15);
  // The tank's 20 x 20 interior in 1 wall + 2 dummy layers, open top: 26 x 23 lattice cells less
  // the interior's 400; the wall layer is the bed row (22) and two side columns (2 x 20).
  const long tank_wall = 22 + 2 * 20, tank_dummy = 26 * 23 - 400 - tank_wall;
  CHECK(store.range(ParticleKind::Wall).size() == tank_wall + 2 * 15 + 2 * 2);
  CHECK(store.range(ParticleKind::Dummy).size() == tank_dummy + 2 * 13);
  // The fluid block's 20 x 10 lattice less the 4 columns the pillar stands in (its particles at
  // x = 0.085 ... 0.115; a fluid particle within 0.99 l0 of them is left out): 200 - 40.
  CHECK(store.range(ParticleKind::Fluid).size() == 200 - 40);
  const auto& pos = store.column<engine::Position>();
  double closest = 1e9;
  for (engine::Index i = store.range(ParticleKind::Fluid).begin; i < store.range(ParticleKind::Fluid).end; ++i)
    for (const engine::Index p : bodies[1].particles)
      closest = std::min(closest, (pos[engine::as_size(i)] - pos[engine::as_size(p)]).norm());
  CHECK(closest == doctest::Approx(0.01).epsilon(1e-9));  // one spacing: the lattice, no overlap
  // The run goes on through the built-in systems like any scene's.
  CHECK_NOTHROW(sim->step());
}

TEST_CASE("ScenePrimitives.a_scene_table_of_an_unregistered_primitive_is_an_unknown_key") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);  // no [[pillar]] here
  CHECK_THROWS_WITH_AS(engine::Simulation::from_string(kPillarScene, "pillar.toml", {}, registry, {}),
                       doctest::Contains("pillar"), engine::SceneError);
}

TEST_CASE("ScenePrimitives.bodies_are_numbered_in_registration_order_and_each_floe_knows_its_body") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  auto sim = engine::Simulation::from_string(R"(dimension = 3
spacing = 0.01
end_time = 0.01
solver = "dem"
gravity = [0.0, 0.0, 0.0]
[domain]
min = [-0.1, -0.1, -0.1]
max = [0.5, 0.5, 0.5]
[material.ice]
youngs_modulus = 1e7
poisson_ratio = 0.3
friction = 0.3
[[floe]]
label = "single"
size = [0.05, 0.05, 0.03]
centre = [0.3, 0.2, 0.2]
density = 900.0
material = "ice"
[[tank]]
min = [0.0, 0.0, 0.0]
max = [0.4, 0.4, 0.4]
material = "ice"
[[floe_array]]
rows = 1
columns = 2
gap = 0.02
size = [0.05, 0.05, 0.03]
centre = [0.1, 0.2, 0.1]
density = 900.0
material = "ice"
)",
                                             "order.toml", {}, registry, {});
  const auto& bodies = sim->resources().get<engine::BodyStore>().bodies;
  const auto& d = sim->scene();
  REQUIRE(bodies.size() == 4);
  CHECK(bodies[0].label == "tank0");  // the tank first although the file lists a floe before it
  const auto& floes = systems::scene::floes(d);
  REQUIRE(floes.size() == 3);
  for (const auto& f : floes) CHECK(bodies[engine::as_size(f.body)].label == f.label);
  CHECK(floes[0].label == "single");  // [[floe]] tables, then the arrays
  CHECK(floes[1].label == "A1");
  REQUIRE(d.bodies.size() == 4);
  CHECK(d.bodies[3].what == "floe 'A2'");
  CHECK(d.bodies[0].material == "ice");
}
