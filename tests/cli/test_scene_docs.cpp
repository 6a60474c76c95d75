// SPDX-License-Identifier: MIT
// scenes/README.md is written by hand; this keeps it true to the registry: every registered
// observer (`[[observable]] type`), scene primitive (`[[name]]`) and floe shape (`shape`) must be
// named there, so adding one without documenting it fails here.
#include "systems/scene/floe_shape.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string scenes_readme() {
  std::ifstream in(std::string(FLOE_SOURCE_DIR) + "/scenes/README.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("SceneDocs.every_registered_observer_primitive_and_floe_shape_is_in_scenes_readme") {
  const std::string doc = scenes_readme();
  REQUIRE(!doc.empty());
  const auto& registry = floe_test::registry();
  int observers = 0;
  for (const auto& e : registry.entries()) {
    if (e.name.rfind("observe/", 0) != 0) continue;
    ++observers;
    const std::string type = e.name.substr(std::string("observe/").size());
    CHECK_MESSAGE(doc.find("`" + type + "`") != std::string::npos,
                  "scenes/README.md does not name the observable type `" << type << "` (" << e.name << ")");
  }
  CHECK(observers >= 10);  // the registry really was walked
  for (const auto& p : registry.primitives())
    CHECK_MESSAGE(doc.find("`[[" + p.name + "]]`") != std::string::npos,
                  "scenes/README.md does not document the scene table `[[" << p.name << "]]`");
  const auto* shapes = registry.find_extension<systems::scene::FloeShapes>();
  REQUIRE(shapes != nullptr);
  for (const auto& s : shapes->entries())
    CHECK_MESSAGE(doc.find("\"" + s.name + "\"") != std::string::npos,
                  "scenes/README.md does not name the floe shape \"" << s.name << "\"");
}
