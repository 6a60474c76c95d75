// SPDX-License-Identifier: MIT
#include "engine/store/core_components.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>

using namespace engine;

namespace {
const char* kTwoParticles = R"(
dimension = 2
spacing = 0.01
end_time = 1.0
gravity = [0.0, 0.0]
systems = ["mps/time_step", "neighbour/cell_list", "mps/collision"]
[domain]
min = [-0.5, -0.5]
max = [0.5, 0.5]
[time]
max_velocity = 1.0
dt = 0.001
[[fluid_block]]
min = [0.0, 0.0]
max = [%W%, %H%]
)";

std::string scene(double w, double h) {
  std::string s = kTwoParticles;
  s.replace(s.find("%W%"), 3, std::to_string(w));
  s.replace(s.find("%H%"), 3, std::to_string(h));
  return s;
}
}  // namespace

TEST_CASE("Collision.head_on_pair_rebounds_with_the_coefficient_of_restitution") {
  auto sim = floe_test::load_text(scene(0.02, 0.01));
  auto& pos = sim->store().column<Position>();
  auto& vel = sim->store().column<Velocity>();
  REQUIRE(pos.size() == 2);
  pos[0] = Vec3(0.0, 0, 0.0), pos[1] = Vec3(0.005, 0, 0.0);  // 0.5 l0 apart, closer than alpha1 l0
  vel[0] = Vec3(0.1, 0, 0), vel[1] = Vec3(-0.1, 0, 0);
  sim->step();
  // Relative normal velocity after = -alpha2 x before (alpha2 = 0.2); momentum unchanged.
  CHECK(vel[0].x() == doctest::Approx(-0.02).epsilon(1e-12));
  CHECK(vel[1].x() == doctest::Approx(0.02).epsilon(1e-12));
}

TEST_CASE("Collision.conserves_momentum_in_a_disordered_cloud") {
  auto sim = floe_test::load_text(scene(0.12, 0.12));
  auto& pos = sim->store().column<Position>();
  auto& vel = sim->store().column<Velocity>();
  unsigned state = 7u;
  auto rnd = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 24) - 0.5;
  };
  for (std::size_t i = 0; i < pos.size(); ++i) {
    pos[i] += 0.006 * Vec3(rnd(), 0.0, rnd());
    vel[i] = Vec3(0.5 * rnd(), 0.0, 0.5 * rnd());
  }
  Vec3 before = Vec3::Zero();
  double ke_before = 0;
  for (const auto& v : vel) before += v, ke_before += v.squaredNorm();
  const auto old = vel;
  sim->step();
  Vec3 after = Vec3::Zero();
  double ke_after = 0;
  int changed = 0;
  for (std::size_t i = 0; i < vel.size(); ++i) after += vel[i], ke_after += vel[i].squaredNorm(), changed += vel[i] != old[i];
  CHECK(changed > 20);                 // many collisions happened
  CHECK(ke_after < ke_before);         // inelastic (alpha2 < 1)
  CHECK((after - before).norm() < 1e-12 * static_cast<double>(vel.size()));
}
