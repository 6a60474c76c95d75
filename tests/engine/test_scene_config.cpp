// SPDX-License-Identifier: MIT
#include "engine/scene/config.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>

using namespace engine;

TEST_CASE("SceneConfig.unknown_key_is_named_with_what_is_accepted") {
  auto cfg = SceneConfig::from_string("spacing = 0.01\nspacng = 2\n", "s.toml");
  ConfigTable root(cfg, &cfg->root(), "", "");
  root.require_real("spacing", Bounds::positive(), "l0");
  CHECK_THROWS_WITH_AS(cfg->check_unknown_keys(),
                       doctest::Contains("s.toml:2: unknown key 'spacng' in the top level (did you mean 'spacing'?)"),
                       SceneError);
}

TEST_CASE("SceneConfig.wrong_type_and_out_of_range_name_file_line_and_key") {
  auto cfg = SceneConfig::from_string("[time]\ncourant = \"fast\"\nmax_velocity = -1\n", "s.toml");
  ConfigTable root(cfg, &cfg->root(), "", "");
  auto time = root.table("time", "");
  CHECK_THROWS_WITH_AS(time.get_real("courant", 0.2, Bounds::open_closed(0, 1), ""),
                       doctest::Contains("s.toml:2: [time] courant: is a string, expected a number in (0, 1]"),
                       SceneError);
  CHECK_THROWS_WITH_AS(time.require_real("max_velocity", Bounds::positive(), ""),
                       doctest::Contains("[time] max_velocity: -1 is out of range; accepted: a number > 0"), SceneError);
}

TEST_CASE("SceneConfig.set_override_reaches_nested_keys_and_parses_values") {
  auto cfg = SceneConfig::from_string("spacing = 0.01\n[time]\ncourant = 0.2\n", "s.toml");
  cfg->set_override("spacing=0.004");
  cfg->set_override("time.courant=0.1");
  cfg->set_override("system.mps/pressure_poisson.preconditioner=none");
  ConfigTable root(cfg, &cfg->root(), "", "");
  CHECK(root.require_real("spacing", Bounds::positive(), "") == doctest::Approx(0.004));
  CHECK(root.table("time", "").get_real("courant", 0.2, Bounds::positive(), "") == doctest::Approx(0.1));
  CHECK(root.table("system", "").table("mps/pressure_poisson", "").get_string("preconditioner", "", "") == "none");
  CHECK_THROWS_AS(cfg->set_override("novalue"), SceneError);
}

TEST_CASE("SceneConfig.vectors_have_the_scene_dimension") {
  auto cfg = SceneConfig::from_string("a = [1.0, 2.0]\nb = [1.0, 2.0, 3.0]\n", "s.toml");
  ConfigTable root(cfg, &cfg->root(), "", "");
  const Vec3 a = root.require_vector("a", 2, "");
  CHECK(a.x() == 1.0);
  CHECK(a.y() == 0.0);  // 2D vectors are [x, z]
  CHECK(a.z() == 2.0);
  CHECK_THROWS_WITH_AS(root.require_vector("b", 2, ""), doctest::Contains("expected 2 numbers [x, z]"), SceneError);
}
