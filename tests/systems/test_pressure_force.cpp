// SPDX-License-Identifier: MIT
// The pressure force on a floe (paper Eqs. 30-31), on prescribed pressure fields: a uniform
// pressure on a closed body gives no net force and no torque (whatever its orientation), and
// a hydrostatic field gives Archimedes' force exactly and no torque about the centre.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

using namespace engine;

namespace {
std::unique_ptr<Simulation> held_floe(const std::string& rotation, const std::string& gravity = "[0.0, 0.0, 0.0]") {
  return floe_test::load_text(fmt::format(R"(
dimension = 3
spacing = 0.005
end_time = 1.0
gravity = {}
systems = ["dem/frame_step", "dem/contact_search", "couple/pressure_force"]
[domain]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 1.0]
[[floe]]
label = "F"
size = [0.04, 0.03, 0.02]
centre = [0.0, 0.0, 0.0]
rotation_deg = {}
density = 868.0
material = "pp"
fixed = true
[material.pp]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
)",
                                          gravity, rotation));
}
}  // namespace

TEST_CASE("PressureForce.uniform_pressure_gives_no_net_force_or_torque_on_a_closed_floe") {
  for (const char* rot : {"[0.0, 0.0, 0.0]", "[20.0, -35.0, 50.0]"}) {
    auto sim = held_floe(rot);
    auto& p = sim->store().column<systems::Pressure>();
    std::fill(p.begin(), p.end(), 1000.0);
    sim->step();
    const auto& b = sim->resources().get<BodyStore>().bodies.front();
    // Scale: the force of 1000 Pa on one face, 1000 x 0.04 x 0.03 = 1.2 N.
    CAPTURE(rot);
    CHECK(b.force_hydro.norm() < 1e-12 * 1.2);
    CHECK(b.torque_hydro.norm() < 1e-12 * 1.2 * 0.05);
  }
}

TEST_CASE("PressureForce.hydrostatic_field_gives_archimedes_exactly_and_no_torque") {
  for (const char* rot : {"[0.0, 0.0, 0.0]", "[0.0, 0.0, 30.0]"}) {
    auto sim = held_floe(rot, "[0.0, 0.0, -9.81]");
    auto& p = sim->store().column<systems::Pressure>();
    const auto& pos = sim->store().column<Position>();
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = 1000.0 * 9.81 * (0.05 - pos[i].z());
    sim->step();
    const auto& b = sim->resources().get<BodyStore>().bodies.front();
    // Fully submerged in p = rho g (z0 - z): the force is rho g V, V = 8 x 6 x 4 cells of
    // (5 mm)^3, exactly (each exposed face gets the pressure at its centre); no torque.
    const double archimedes = 1000.0 * 9.81 * 0.04 * 0.03 * 0.02;
    CAPTURE(rot);
    MESSAGE(fmt::format("F_h = ({:.3g}, {:.3g}, {:.6f}) N, rho g V = {:.6f} N", b.force_hydro.x(), b.force_hydro.y(), b.force_hydro.z(),
                        archimedes));
    CHECK(b.force_hydro.z() == doctest::Approx(archimedes).epsilon(1e-12));
    CHECK(std::abs(b.force_hydro.x()) < 1e-12 * archimedes);
    CHECK(std::abs(b.force_hydro.y()) < 1e-12 * archimedes);
    CHECK(b.torque_hydro.norm() < 1e-12 * archimedes * 0.05);
  }
}
