// SPDX-License-Identifier: MIT
#include "tests/support/system_fixture.hpp"

#include "engine/store/core_components.hpp"
#include "systems/scene/floe.hpp"
#include "systems/shapes/cuboid.hpp"
#include "tests/support/scene_runner.hpp"
#include "systems/components/particle_kind.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace floe_test {

struct SystemFixture::Added {
  std::shared_ptr<engine::SceneConfig> params_config;
  std::unique_ptr<engine::ConfigTable> params_root, params;
  std::unique_ptr<engine::System> system;
  engine::AccessList access;
  std::unique_ptr<engine::StepContext> context;
};

SystemFixture::SystemFixture(int dimension, double spacing, const std::string& scene_keys, engine::Vec3 gravity)
{
  desc_.config = engine::SceneConfig::from_string(scene_keys, "(fixture scene keys)");
  auto& info = desc_.info;
  info.name = "fixture", info.file = "(fixture)";
  info.dimension = dimension, info.spacing = spacing, info.gravity = gravity;
  info.domain_min = engine::Vec3::Constant(-1.0), info.domain_max = engine::Vec3::Constant(1.0);
  desc_.end_time = 1e9;
  resources_.emplace<engine::BodyStore>().set_channels(registry().body_loads());
  resources_.emplace<engine::Clock>().end_time = desc_.end_time;
  resources_.emplace<engine::Observables>();
  resources_.emplace<engine::ObservedTables>();
  set_particles({});
}

SystemFixture::~SystemFixture() = default;

engine::Body& SystemFixture::add_floe(const std::string& label, const engine::Vec3& centre, double mass, const engine::Vec3& size) {
  systems::scene::Floe f;
  f.label = label, f.centre = centre, f.mass = mass;
  // The shape reads its `size` as from a scene table (so systems that ask for it get a cuboid).
  const std::string edges = desc_.info.dimension == 2 ? fmt::format("[{}, {}]", size.x(), size.z())
                                                        : fmt::format("[{}, {}, {}]", size.x(), size.y(), size.z());
  auto cfg = engine::SceneConfig::from_string("size = " + edges, "(fixture floe)");
  engine::ConfigTable table(cfg, &cfg->root(), "", "");
  systems::scene::FloeShapeArgs args{table, desc_.info};
  f.shape = std::make_shared<systems::shapes::Cuboid>(args);
  auto* floes = desc_.find<systems::scene::Floes>();
  if (!floes) floes = static_cast<systems::scene::Floes*>(
                  desc_.primitives.emplace_back(std::make_shared<systems::scene::Floes>()).get());
  f.table_index = floes->floes.size();
  f.body = static_cast<engine::Index>(bodies().bodies.size());
  floes->floes.push_back(f);
  engine::Body b;
  b.label = label, b.motion = engine::BodyMotion::Free, b.mass = mass, b.com = centre;
  b.loads.assign(bodies().channels.size(), engine::BodyLoad{});
  desc_.bodies.push_back({fmt::format("floe '{}'", label), ""});
  bodies().bodies.push_back(std::move(b));
  return bodies().bodies.back();
}

void SystemFixture::set_particles(const std::vector<FixtureParticle>& particles) {
  if (!systems_.empty()) throw std::logic_error("SystemFixture: lay the particles out before adding a system");
  std::vector<engine::Index> count(systems::kParticleKindCount, 0);
  for (const auto& p : particles) ++count[static_cast<std::size_t>(p.kind)];
  store_.set_layout(systems::particle_kind_names(), count);
  auto& pos = store_.declare<engine::Position>();
  auto& vel = store_.declare<engine::Velocity>();
  auto& kind = store_.declare<engine::Kind>();
  auto& bid = store_.declare<engine::BodyId>();
  auto& pid = store_.declare<engine::ParticleId>();
  auto& off = store_.declare<engine::BodyOffset>();
  std::vector<engine::Index> next(systems::kParticleKindCount, 0);
  for (std::size_t k = 0; k < systems::kParticleKindCount; ++k) next[k] = store_.range(static_cast<systems::ParticleKind>(k)).begin;
  for (auto& b : bodies().bodies) b.particles.clear();
  for (const auto& p : particles) {
    const auto i = static_cast<std::size_t>(next[static_cast<std::size_t>(p.kind)]++);
    pos[i] = p.r, vel[i] = p.u, kind[i] = static_cast<std::uint8_t>(p.kind), bid[i] = p.body, off[i] = p.offset;
    if (p.body >= 0) bodies().bodies.at(static_cast<std::size_t>(p.body)).particles.push_back(static_cast<engine::Index>(i));
  }
  for (std::size_t i = 0; i < pid.size(); ++i) pid[i] = static_cast<engine::Index>(i);
}

engine::System& SystemFixture::add(const std::string& name, const std::string& params) {
  auto a = std::make_unique<Added>();
  a->params_config = engine::SceneConfig::from_string("[fixture]\n" + params, "(fixture " + name + ")");
  a->params_root = std::make_unique<engine::ConfigTable>(a->params_config, &a->params_config->root(), "", "");
  a->params = std::make_unique<engine::ConfigTable>(a->params_root->table("fixture", ""));
  engine::ConfigTable root(desc_.config, &desc_.config->root(), "", "");
  engine::SystemArgs args{*a->params, root, desc_.info, desc_, registry()};
  a->system = registry().create(name, args, "fixture");
  a->params_config->check_unknown_keys();  // a misspelt parameter fails here, as in a scene
  a->system->declare(a->access);
  // As the engine refuses a scene whose systems read a resource nobody writes: here the
  // systems that compute it must be added first.
  for (const auto& item : a->access.items())
    if (item.resource && !item.write && !item.optional && !resources_.has(item.name))
      throw std::logic_error(fmt::format("SystemFixture: '{}' reads '{}', which no system added before it writes (add "
                                         "the one that computes it first)",
                                         name, item.name));
  for (const auto& item : a->access.items()) {
    if (item.create_column) item.create_column(store_);
    if (item.create_resource) item.create_resource(resources_);
  }
  a->context = std::make_unique<engine::StepContext>(store_, resources_, desc_.info, diagnostics_, *a->system, a->access);
  systems_.push_back(std::move(a));
  return *systems_.back()->system;
}

void SystemFixture::run(double time) {
  auto& clock = resources_.get<engine::Clock>();
  if (!setup_done_) {
    for (auto& a : systems_) a->system->setup(*a->context);
    setup_done_ = true;
  }
  clock.time = time;
  for (auto& a : systems_) a->system->run(*a->context);
}

double SystemFixture::observable(const std::string& name) const {
  for (const auto& [n, v] : resources_.get<engine::Observables>().values)
    if (n == name) return v;
  throw std::logic_error("SystemFixture: no observable '" + name + "'");
}

}  // namespace floe_test
