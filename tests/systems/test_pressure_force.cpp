// SPDX-License-Identifier: MIT
// The pressure force on a floe (paper Eqs. 30-31), on prescribed pressure fields: a uniform
// pressure on a closed body gives no net force and no torque (whatever its orientation), and
// a hydrostatic field gives Archimedes' force exactly and no torque about the centre.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "systems/components/particle_kind.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

using namespace engine;

namespace {
std::unique_ptr<Simulation> held_floe(const std::string& rotation, const std::string& gravity = "[0.0, 0.0, 0.0]",
                                      bool fixed = true, const std::string& coupling_keys = "") {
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
fixed = {}
[material.pp]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
[system."couple/pressure_force"]
collision_reaction = false  # the pressure alone: no fluid, so no mps/collision to record any
{}
)",
                                          gravity, rotation, fixed, coupling_keys));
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
    CHECK(floe_test::hydro(b).force.norm() < 1e-12 * 1.2);
    CHECK(floe_test::hydro(b).torque.norm() < 1e-12 * 1.2 * 0.05);
  }
}

TEST_CASE("PressureForce.hydrostatic_field_gives_archimedes_exactly_and_no_torque") {
  // Rotations about each axis and about all three: the exposed faces then point along every
  // direction of the field, and each face centre must still get its own pressure.
  for (const char* rot : {"[0.0, 0.0, 0.0]", "[0.0, 0.0, 30.0]", "[30.0, 0.0, 0.0]", "[0.0, -40.0, 0.0]", "[25.0, 40.0, -60.0]"}) {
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
    const engine::Vec3 fh = floe_test::hydro(b).force;
    MESSAGE(fmt::format("F_h = ({:.3g}, {:.3g}, {:.6f}) N, rho g V = {:.6f} N", fh.x(), fh.y(), fh.z(),
                        archimedes));
    CHECK(floe_test::hydro(b).force.z() == doctest::Approx(archimedes).epsilon(1e-12));
    CHECK(std::abs(floe_test::hydro(b).force.x()) < 1e-12 * archimedes);
    CHECK(std::abs(floe_test::hydro(b).force.y()) < 1e-12 * archimedes);
    CHECK(floe_test::hydro(b).torque.norm() < 1e-12 * archimedes * 0.05);
  }
}

// The field the PPE solves in still water puts P = 0 at the surface particles' centres, half a
// spacing below the water's top z_w: P = rho g (z_w - l0/2 - z), zero above. On the floe (z from
// -1 to +1 cm, l0 = 5 mm) with z_w = 5 mm, its two lower rows are wet, the row at the surface
// particles' level holds P = 0 and the top row is dry. surface_head adds rho |g| l0/2 to each
// wet face, so the bottom faces take rho g (z_w - z_bottom) and the force is the weight of the
// water below z_w, exactly; without it the floe feels the water below z_w - l0/2 only (5/6 of
// it here), which is what made floating blocks ride half a spacing deep.
TEST_CASE("PressureForce.the_surface_head_gives_archimedes_exactly_on_the_field_the_ppe_solves") {
  const double rho_g = 1000.0 * 9.81, l0 = 0.005, water_top = 0.005;
  const double archimedes = rho_g * 0.04 * 0.03 * (water_top + 0.01);
  for (const bool head : {false, true}) {
    auto sim = held_floe("[0.0, 0.0, 0.0]", "[0.0, 0.0, -9.81]", true,
                         fmt::format("surface_head = {}", head ? "true" : "false"));
    auto& p = sim->store().column<systems::Pressure>();
    const auto& pos = sim->store().column<Position>();
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = std::max(0.0, rho_g * (water_top - 0.5 * l0 - pos[i].z()));
    sim->step();
    const auto& b = sim->resources().get<BodyStore>().bodies.front();
    const engine::Vec3 fh = floe_test::hydro(b).force;
    CAPTURE(head);
    MESSAGE(fmt::format("surface_head = {}: F_h,z = {:.6f} N, rho g V_sub = {:.6f} N", head, fh.z(), archimedes));
    CHECK(fh.z() == doctest::Approx(head ? archimedes : archimedes * 5.0 / 6.0).epsilon(1e-12));
    CHECK(std::abs(fh.x()) < 1e-12 * archimedes);
    CHECK(std::abs(fh.y()) < 1e-12 * archimedes);
    CHECK(floe_test::hydro(b).torque.norm() < 1e-12 * archimedes * 0.05);
  }
}

// A free floe accelerating at a (here set by hand: the coupling alone runs, nothing moves it) in
// fluid that accelerates with it, where grad P = rho (g - a) (Euler's equation in the body's
// frame). The force is -integral of grad P = rho V (a - g), the buoyancy of the apparent
// gravity g - a, whatever the orientation, and no torque about the centre. The coupling carries
// each particle's pressure to its face with the body's mean acceleration over the last fluid
// step, (v_n - v_n-1) / dt: the test gives the body the velocity a dt between two steps, and a
// last-sub-step contact force far from the step's mean. Before, the carry-out used
// g + (F_h + F_c)/m with the last sub-step's F_c: here 50 a plus last step's buoyancy.
TEST_CASE("PressureForce.accelerating_floe_in_fluid_accelerating_with_it_gets_rho_v_times_a_minus_g") {
  const Vec3 g(0.0, 0.0, -9.81), a(2.0, -1.0, 3.0);
  for (const char* rot : {"[0.0, 0.0, 0.0]", "[30.0, 0.0, 0.0]", "[0.0, -40.0, 0.0]", "[25.0, 40.0, -60.0]"}) {
    auto sim = held_floe(rot, "[0.0, 0.0, -9.81]", false);
    auto& body = sim->resources().get<BodyStore>().bodies.front();
    REQUIRE(body.motion == BodyMotion::Free);
    auto& p = sim->store().column<systems::Pressure>();
    const auto& pos = sim->store().column<Position>();
    // P = rho (g - a).(r - r_top), with r_top far along a - g so that P > 0 on the whole floe.
    const Vec3 top = 0.1 * (a - g).normalized();
    auto fill = [&] {
      for (std::size_t i = 0; i < p.size(); ++i) p[i] = 1000.0 * (g - a).dot(pos[i] - top);
    };
    fill();
    sim->step();  // at rest so far
    const double dt = sim->resources().get<Clock>().dt;
    REQUIRE(dt > 0.0);
    body.velocity = a * dt;  // what a step of acceleration a does
    // ... for instance a contact spike at the end of the step, 50 times the step's mean force,
    // which the fluid never saw: it must not enter the hydrodynamic force.
    floe_test::contact(body).force = 50.0 * body.mass * a;
    fill();
    sim->step();
    const Vec3 expected = 1000.0 * 0.04 * 0.03 * 0.02 * (a - g);
    CAPTURE(rot);
    MESSAGE(fmt::format("F_h = ({:.6f}, {:.6f}, {:.6f}) N, rho V (a - g) = ({:.6f}, {:.6f}, {:.6f}) N", floe_test::hydro(body).force.x(),
                        floe_test::hydro(body).force.y(), floe_test::hydro(body).force.z(), expected.x(), expected.y(), expected.z()));
    CHECK((floe_test::hydro(body).force - expected).norm() < 1e-9 * expected.norm());
    CHECK(floe_test::hydro(body).torque.norm() < 1e-9 * expected.norm() * 0.05);
  }
}

// The fluid's collisions with a floe (mps/collision, Eqs. 11-13) change the fluid's momentum:
// with `collision_reaction` the floe takes exactly the opposite impulse (F dt = -m du, at the
// particle it was hit at, so also the torque about its centre); without it (Eq. 30, the
// default) the floe feels nothing of them. One fluid particle, no pressure (no PPE runs), moving
// at 1 m/s at a held floe's wall particle 0.5 l0 away, off the centre line: the only load is the
// collision's.
TEST_CASE("PressureForce.collision_reaction_gives_the_floe_the_momentum_the_fluid_loses_in_collisions") {
  for (const bool reaction : {false, true}) {
    auto sim = floe_test::load_text(fmt::format(R"(
dimension = 3
spacing = 0.005
end_time = 1.0
gravity = [0.0, 0.0, 0.0]
systems = ["mps/time_step", "neighbour/cell_list", "mps/collision", "dem/frame_step", "dem/contact_search", "couple/pressure_force"]
[domain]
min = [-0.2, -0.2, -0.2]
max = [0.2, 0.2, 0.2]
[fluid]
density = 1000.0
[time]
max_velocity = 1.0
dt = 0.0005
[[fluid_block]]
min = [-0.1, -0.1, -0.1]
max = [-0.095, -0.095, -0.095]
[[floe]]
label = "F"
size = [0.02, 0.02, 0.02]
centre = [0.0, 0.0, 0.0]
density = 868.0
material = "pp"
fixed = true
[material.pp]
youngs_modulus = 3.3e9
poisson_ratio = 0.40
friction = 0.412
[system."couple/pressure_force"]
collision_reaction = {}
)",
                                                reaction));
    auto& store = sim->store();
    auto& pos = store.column<Position>();
    auto& vel = store.column<Velocity>();
    const auto fluid = store.range(systems::ParticleKind::Fluid);
    REQUIRE(fluid.size() == 1);
    // The floe's wall particle on its -x face nearest to (y, z) = (0.0075, 0.0025): off centre.
    const auto floe = store.range(systems::ParticleKind::FloeWall);
    Index hit = floe.begin;
    for (Index j = floe.begin; j < floe.end; ++j) {
      const Vec3 d = pos[as_size(j)] - Vec3(-0.0075, 0.0075, 0.0025), e = pos[as_size(hit)] - Vec3(-0.0075, 0.0075, 0.0025);
      if (d.norm() < e.norm()) hit = j;
    }
    const auto si = as_size(fluid.begin);
    pos[si] = pos[as_size(hit)] - Vec3(0.0025, 0.0, 0.0);  // 0.5 l0 in front of it, approaching at 1 m/s
    vel[si] = Vec3(1.0, 0.0, 0.0);
    sim->step();
    const double m = 1000.0 * 0.005 * 0.005 * 0.005;
    const Vec3 fluid_momentum_change = m * (vel[si] - Vec3(1.0, 0.0, 0.0));
    REQUIRE(fluid_momentum_change.x() < -0.5 * m);  // it rebounded: the collision acted
    const auto& body = sim->resources().get<BodyStore>().bodies.front();
    const double dt = sim->resources().get<Clock>().dt;
    const Vec3 impulse = floe_test::hydro(body).force * dt;
    CAPTURE(reaction);
    if (!reaction) {
      CHECK(impulse.norm() == 0.0);
      continue;
    }
    // Newton's third law, to round-off; the torque of that impulse at the particle hit.
    CHECK((impulse + fluid_momentum_change).norm() < 1e-12 * fluid_momentum_change.norm());
    const Vec3 torque = (pos[as_size(hit)] - body.com).cross(-fluid_momentum_change / dt);
    CHECK((floe_test::hydro(body).torque - torque).norm() < 1e-12 * torque.norm());
    CHECK(torque.norm() > 0.0);
  }
}
