// SPDX-License-Identifier: MIT
// Observers read straight off a still water column: a gauge over the water reads its level, a
// gauge over the dry bed reads the bed, and a front that is not there reads "none" (0). The
// same column is placed once above and once entirely below z = 0 / x = 0, where the maximum
// of all-negative coordinates must not come out as 0 (the reduction once started at 0.0: a dry
// gauge read l0/2 instead of bed_z, and a tank below z = 0 read the level 0.5 l0).
#include "engine/store/core_components.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

namespace {
/// A 2D tank [x0, x0 + 0.2] x [z0, z0 + 0.2] with a still column 0.1 m wide and 0.1 m deep at
/// its left end; gauges over the water (x0 + 0.05) and over the dry bed (x0 + 0.15).
std::map<std::string, double> observe_column(double x0, double z0) {
  auto sim = floe_test::load_text(fmt::format(R"(
dimension = 2
spacing = 0.01
end_time = 0.002
[domain]
min = [{0}, {1}]
max = [{2}, {3}]
[time]
max_velocity = 1.0
[[tank]]
min = [{4}, {5}]
max = [{6}, {7}]
[[fluid_block]]
min = [{4}, {5}]
max = [{8}, {9}]
[[observable]]
type = "water_level"
name = "wet_m"
x = {10}
bed_z = {5}
[[observable]]
type = "water_level"
name = "dry_m"
x = {11}
bed_z = {5}
[[observable]]
type = "surge_front"
name = "front_m"
origin_x = {4}
bed_z = {5}
[[observable]]
type = "surge_front"
name = "bore_m"
origin_x = {4}
bed_z = {5}
still_depth = 0.15
)",
                                              x0 - 0.05, z0 - 0.05, x0 + 0.25, z0 + 0.25, x0, z0, x0 + 0.2, z0 + 0.2, x0 + 0.1,
                                              z0 + 0.1, x0 + 0.05, x0 + 0.15));
  sim->step();
  sim->observe();
  std::map<std::string, double> m;
  for (const auto& [n, v] : sim->resources().get<engine::Observables>().values) m[n] = v;
  return m;
}
}  // namespace

TEST_CASE("Observers.water_level_and_surge_front_read_a_still_column_anywhere_in_space") {
  const double l0 = 0.01;
  for (auto [x0, z0] : {std::pair{0.0, 0.0}, std::pair{-0.6, -0.5}}) {
    CAPTURE(x0);
    CAPTURE(z0);
    const auto m = observe_column(x0, z0);
    MESSAGE(fmt::format("wet {:.4f} dry {:.4f} front {:.4f} bore {:.4f} (bed z {})", m.at("wet_m"), m.at("dry_m"), m.at("front_m"),
                        m.at("bore_m"), z0));
    // The column's top particle centre is 0.095 m above the bed; + l0/2 is its surface 0.1 m.
    CHECK(std::abs(m.at("wet_m") - (z0 + 0.1)) < 0.1 * l0);
    CHECK(m.at("dry_m") == z0);                              // no water at the gauge: the bed
    CHECK(std::abs(m.at("front_m") - 0.1) < 0.1 * l0);       // the column's own edge, from the back wall
    CHECK(m.at("bore_m") == 0.0);                            // no water above 0.15 m + l0: no bore front
  }
}

// The observers below run alone on a hand-made store (tests/support/system_fixture.hpp): each is
// fed a state whose answer is known in closed form, including the cases where a running
// maximum must not forget or a window must close.
#include "systems/components/dem.hpp"
#include "systems/common/kernel.hpp"
#include "systems/components/mps.hpp"
#include "tests/support/system_fixture.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>

using engine::Vec3;

TEST_CASE("Observers.drift_is_the_largest_distance_a_floe_came_from_its_start") {
  floe_test::SystemFixture f(3, 0.01);
  f.add_floe("A", Vec3(0.1, 0.1, 0.1), 1.0);
  f.add_floe("B", Vec3(0.3, 0.1, 0.1), 1.0);
  f.add("observe/drift", "name = \"all_m\"");
  f.add("observe/drift", "name = \"b_m\"\nbody = \"B\"");
  f.run(0.0);
  CHECK(f.observable("all_m") == 0.0);
  auto& b = f.bodies().bodies;
  b[0].com += Vec3(0.03, 0.0, 0.04);  // 0.05 m away (3-4-5)
  f.run(0.1);
  CHECK(f.observable("all_m") == doctest::Approx(0.05).epsilon(1e-12));
  CHECK(f.observable("b_m") == 0.0);  // only B counts
  b[0].com = Vec3(0.11, 0.1, 0.1), b[1].com += Vec3(0.0, -0.02, 0.0);
  f.run(0.2);
  CHECK(f.observable("all_m") == doctest::Approx(0.05).epsilon(1e-12));  // the largest, not the last
  CHECK(f.observable("b_m") == doctest::Approx(0.02).epsilon(1e-12));
}

TEST_CASE("Observers.max_displacement_keeps_each_floes_largest_excursion_inside_its_window") {
  floe_test::SystemFixture f(3, 0.01);
  f.add_floe("B1", Vec3(0.1, 0.0, 0.0), 1.0);
  f.add_floe("B2", Vec3(0.2, 0.0, 0.0), 1.0);
  f.add("observe/max_displacement", "name = \"max_dx\"\nt_end = 1.0");
  auto& b = f.bodies().bodies;
  b[0].com.x() -= 0.07, b[1].com.x() += 0.02, b[1].com.z() += 0.5;  // |dx|, either way; z does not count
  f.run(0.5);
  CHECK(f.observable("max_dx_B1") == doctest::Approx(0.07).epsilon(1e-12));
  CHECK(f.observable("max_dx_B2") == doctest::Approx(0.02).epsilon(1e-12));
  b[1].com.x() += 0.10;
  f.run(1.0);  // the window's end counts
  CHECK(f.observable("max_dx_B2") == doctest::Approx(0.12).epsilon(1e-12));
  b[1].com.x() += 0.30;
  f.run(1.01);  // after it nothing does (paper Fig. 16 reads x up to 1.5 s)
  CHECK(f.observable("max_dx_B2") == doctest::Approx(0.12).epsilon(1e-12));
  CHECK(f.observable("max_dx_B1") == doctest::Approx(0.07).epsilon(1e-12));
}

// E = 1/2 m v^2 + 1/2 w . L - m g . x_cm over the free floes: raising a 2 kg floe by 0.1 m gains
// m g dz = 1.962 J, giving it 1 m/s another 1 J, spinning it (L = I w) 1/2 I w^2; lowering it
// again leaves the largest gain.
TEST_CASE("Observers.energy_gain_is_the_largest_rise_of_the_floes_mechanical_energy") {
  floe_test::SystemFixture f(3, 0.01);
  f.add_floe("F", Vec3(0.0, 0.0, 0.2), 2.0);
  f.add("observe/energy_gain", "name = \"gain_J\"");
  f.run(0.0);
  CHECK(f.observable("gain_J") == 0.0);
  auto& b = f.bodies().bodies[0];
  b.com.z() += 0.1;
  f.run(0.1);
  CHECK(f.observable("gain_J") == doctest::Approx(2.0 * 9.81 * 0.1).epsilon(1e-12));
  b.velocity = Vec3(1.0, 0.0, 0.0);
  b.angular_velocity = Vec3(0.0, 0.0, 3.0), b.angular_momentum = Vec3(0.0, 0.0, 0.01 * 3.0);  // I_zz = 0.01 kg m^2
  f.run(0.2);
  CHECK(f.observable("gain_J") == doctest::Approx(1.962 + 1.0 + 0.5 * 0.01 * 9.0).epsilon(1e-12));
  b.com.z() -= 0.5, b.velocity.setZero(), b.angular_velocity.setZero(), b.angular_momentum.setZero();
  f.run(0.3);
  CHECK(f.observable("gain_J") == doctest::Approx(1.962 + 1.0 + 0.045).epsilon(1e-12));
}

// E = m_p sum_i (1/2 |u_i|^2 - g . r_i) with m_p = rho l0^d, and its largest gain over t = 0.
TEST_CASE("Observers.fluid_energy_is_the_particles_kinetic_plus_potential_energy") {
  floe_test::SystemFixture f(2, 0.01, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n");
  f.set_particles({{Vec3(0.0, 0.0, 0.10)}, {Vec3(0.5, 0.0, 0.30)}, {Vec3(0.2, 0.0, 0.0), Vec3(3.0, 0.0, 4.0)}});
  f.add("observe/fluid_energy", "name = \"E_J\"");
  const double mp = 1000.0 * 0.01 * 0.01;
  const double e0 = mp * (9.81 * 0.10 + 9.81 * 0.30 + 0.5 * 25.0);
  f.run(0.0);
  CHECK(f.observable("E_J") == doctest::Approx(e0).epsilon(1e-12));
  CHECK(f.observable("E_J_gain") == 0.0);
  auto& vel = f.store().column<engine::Velocity>();
  for (auto& v : vel) v.setZero();  // the fast particle stops: E falls by m_p 12.5 J/kg
  f.run(0.1);
  CHECK(f.observable("E_J") == doctest::Approx(e0 - mp * 12.5).epsilon(1e-12));
  CHECK(f.observable("E_J_gain") == 0.0);  // a loss is no gain
}

// The contact observers read the first contact dem/contact_force logged: e = -(v_after . n_b)
// / |v_before| along the impact direction, relative to `other` when given; t_c = end - begin;
// no finished contact reads NaN (written as null).
TEST_CASE("Observers.rebound_ratio_and_contact_time_read_the_first_logged_contact") {
  floe_test::SystemFixture f(3, 0.01);
  f.add_floe("A", Vec3(0.0, 0.0, 0.1), 1.0);
  f.add_floe("B", Vec3(0.1, 0.0, 0.1), 1.0);
  f.add("observe/rebound_ratio", "name = \"e_A\"\nbody = \"A\"");
  f.add("observe/rebound_ratio", "name = \"e_AB\"\nbody = \"A\"\nother = \"B\"");
  f.add("observe/contact_time", "name = \"tc_A\"\nbody = \"A\"");
  auto& log = f.resources().get<systems::ContactLog>();
  log.bodies.resize(2);
  f.run(0.0);
  CHECK(std::isnan(f.observable("e_A")));
  CHECK(std::isnan(f.observable("tc_A")));
  log.bodies[0].contacts_ended = 1, log.bodies[0].first_begin = 0.010, log.bodies[0].first_end = 0.0125;
  log.bodies[0].velocity_before = Vec3(0.0, 0.0, -0.6), log.bodies[0].velocity_after = Vec3(0.1, 0.0, 0.48);
  log.bodies[1].velocity_before = Vec3(0.0, 0.0, 0.2), log.bodies[1].velocity_after = Vec3(0.0, 0.0, 0.0);
  f.run(0.02);
  CHECK(f.observable("e_A") == doctest::Approx(0.8).epsilon(1e-12));  // the sideways 0.1 m/s does not count
  CHECK(f.observable("e_AB") == doctest::Approx(0.48 / 0.8).epsilon(1e-12));  // relative: -0.8 before, +0.48 after
  CHECK(f.observable("tc_A") == doctest::Approx(0.0025).epsilon(1e-12));
}

// The least-squares slope of v . d over the window: a floe sliding with v = v0 + a t (sampled
// inside and outside the window) reads a exactly, whatever v0 and the sideways motion.
TEST_CASE("Observers.slide_accel_fits_the_acceleration_along_its_direction_inside_its_window") {
  floe_test::SystemFixture f(3, 0.01);
  f.add_floe("F", Vec3(0.0, 0.0, 0.1), 1.0);
  f.add("observe/slide_accel", "name = \"a\"\nbody = \"F\"\ndirection = [3.0, 0.0, -4.0]\nt_begin = 0.1\nt_end = 0.3");
  auto& b = f.bodies().bodies[0];
  const Vec3 d = Vec3(3.0, 0.0, -4.0) / 5.0, side = Vec3(0.0, 1.0, 0.0);
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.01 * k;
    // a = 2.5 m/s^2 inside [0.1, 0.3]; outside it the floe does something else entirely.
    const double along = t >= 0.1 && t <= 0.3 ? 0.2 + 2.5 * t : -7.0 * t;
    b.velocity = along * d + std::sin(40 * t) * side;
    f.run(t);
  }
  CHECK(f.observable("a") == doctest::Approx(2.5).epsilon(1e-9));
}

// The probe fits P(r) = a + b . (r - x) by kernel-weighted least squares and reads a: a linear
// field is read exactly wherever the probe sits: in the middle of the water (where a weighted
// mean would be exact too, by symmetry) and 2 mm under its surface, where the kernel's support
// is one-sided and a weighted mean reads the field at the particles' weighted centroid instead.
TEST_CASE("Observers.probe_pressure_reads_a_linear_field_exactly_even_at_the_edge_of_the_water") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n");
  std::vector<floe_test::FixtureParticle> water;
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 10; ++k) water.push_back({Vec3((i + 0.5) * l0, 0.0, (k + 0.5) * l0)});
  f.set_particles(water);
  f.add("observe/probe_pressure", "name = \"mid_Pa\"\nat = [0.1, 0.05]");
  f.add("observe/probe_pressure", "name = \"edge_Pa\"\nat = [0.103, 0.093]");
  auto field = [](const Vec3& r) { return 1000.0 * 9.81 * (0.1 - r.z()) + 250.0 * r.x(); };
  const auto& pos = f.store().column<engine::Position>();
  auto& p = f.store().column<systems::Pressure>();
  for (std::size_t i = 0; i < pos.size(); ++i) p[i] = field(pos[i]);
  f.run(0.0);
  CHECK(f.observable("mid_Pa") == doctest::Approx(field(Vec3(0.1, 0.0, 0.05))).epsilon(1e-9));
  CHECK(f.observable("edge_Pa") == doctest::Approx(field(Vec3(0.103, 0.0, 0.093))).epsilon(1e-9));
}

// draft = (water level at the gauge) - (the floe's bottom), both at the particles' cell faces:
// the top fluid particle's centre + l0/2 (a lone drop above the water, with fewer than 3
// neighbours, does not count) minus the lowest floe particle's centre - l0/2. The neighbour
// list the observers share comes from neighbour/cell_list and mps/number_density run first,
// as in a step.
TEST_CASE("Observers.draft_is_the_water_level_at_the_gauge_minus_the_floes_bottom") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n[time]\nmax_velocity = 1.0\n");
  f.add_floe("F", Vec3(0.15, 0.0, 0.08), 1.0);
  std::vector<floe_test::FixtureParticle> particles;
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 7; ++k) {
      const Vec3 r((i + 0.5) * l0, 0.0, (k + 0.5) * l0);  // water to z = 0.07
      if (std::abs(r.x() - 0.15) > 0.03 || r.z() < 0.05) particles.push_back({r});
    }
  particles.push_back({Vec3(0.025, 0.0, 0.125)});  // a drop over the gauge: spray, not the level
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3 o((i - 2.5) * l0, 0.0, (k - 1.0) * l0);
      particles.push_back({Vec3(0.15, 0.0, 0.06) + o, Vec3::Zero(),
                           k == 1 && i > 0 && i < 5 ? systems::ParticleKind::FloeInner : systems::ParticleKind::FloeWall, 0, o});
    }
  f.set_particles(particles);
  f.add("neighbour/cell_list");
  f.add("mps/number_density");  // the pairs and their weights, which the observers count
  f.add("observe/draft", "name = \"draft_m\"\nbody = \"F\"\ngauge_x = 0.025");
  f.add("observe/water_level", "name = \"level_m\"\nx = 0.025");
  f.run(0.0);
  CHECK(f.observable("level_m") == doctest::Approx(0.07).epsilon(1e-12));
  CHECK(f.observable("draft_m") == doctest::Approx(0.07 - 0.045).epsilon(1e-12));  // bottom centre 0.05, face 0.045
}

// volume_error = mean over the bulk (not free surface, n_i >= n0 / 2) of n0 / n_i - 1, and
// volume_error_abs the mean of |n_i / n0 - 1|: fed number densities with known deviations,
// a surface particle and a splash particle that must not count.
TEST_CASE("Observers.volume_error_averages_the_bulk_particles_number_density_deviation") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n");
  std::vector<floe_test::FixtureParticle> water;
  for (int i = 0; i < 6; ++i) water.push_back({Vec3((i + 0.5) * l0, 0.0, 0.005)});
  f.set_particles(water);
  f.add("observe/volume_error", "name = \"ve\"");
  const double n0 = systems::common::Kernel::on_lattice(2, l0, 2.1 * l0).n0;
  auto& nd = f.store().column<systems::NumberDensity>();
  auto& surface = f.store().column<systems::FreeSurface>();
  const std::vector<double> ratio{1.02, 0.98, 1.05, 1.0, 0.3, 0.5};  // n_i / n0
  for (std::size_t i = 0; i < nd.size(); ++i) nd[i] = ratio[i] * n0;
  surface[3] = 1;  // a surface particle does not count, nor one under n0 / 2 (0.3: a splash); 0.5 does
  f.run(0.0);
  const std::vector<double> bulk{1.02, 0.98, 1.05, 0.5};
  double mean = 0, spread = 0;
  for (double r : bulk) mean += (1 / r - 1) / 4, spread += std::abs(r - 1) / 4;
  CHECK(f.observable("ve") == doctest::Approx(mean).epsilon(1e-12));
  CHECK(f.observable("ve_abs") == doctest::Approx(spread).epsilon(1e-12));
}

// The surge front is the largest x of water within 3 l0 of the bed, + l0/2, from origin_x: a
// thin tongue counts, a lone drop ahead of it (under 3 neighbours) and water above the band do
// not; on a wet bed (still_depth) only water higher than the still layer by l0 counts.
TEST_CASE("Observers.surge_front_is_the_leading_edge_of_the_water_on_the_bed") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n[time]\nmax_velocity = 1.0\n");
  std::vector<floe_test::FixtureParticle> water;
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 8; ++k) water.push_back({Vec3(0.1 + (i + 0.5) * l0, 0.0, (k + 0.5) * l0)});  // a column x in [0.1, 0.2]
  for (int i = 10; i < 25; ++i)
    for (int k = 0; k < 2; ++k) water.push_back({Vec3(0.1 + (i + 0.5) * l0, 0.0, (k + 0.5) * l0)});  // a tongue to x = 0.35
  water.push_back({Vec3(0.405, 0.0, 0.005)});  // a drop on the bed ahead of it
  f.set_particles(water);
  f.add("neighbour/cell_list");
  f.add("mps/number_density");
  f.add("observe/surge_front", "name = \"front_m\"\norigin_x = 0.1");
  f.add("observe/surge_front", "name = \"bore_m\"\norigin_x = 0.1\nstill_depth = 0.02");
  f.run(0.0);
  CHECK(f.observable("front_m") == doctest::Approx(0.25).epsilon(1e-12));  // the tongue's end, 0.35 - 0.1
  CHECK(f.observable("bore_m") == doctest::Approx(0.10).epsilon(1e-12));   // the column's, above the 2 cm layer
}

// The front reaches the wall (wall_x - within l0) between two output times: the time is
// interpolated linearly between them, so a front moving at constant speed reads the exact
// arrival, and it is kept once found (NaN, written null, until then).
TEST_CASE("Observers.front_arrival_interpolates_the_time_the_front_reaches_the_wall") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n[time]\nmax_velocity = 1.0\n");
  std::vector<floe_test::FixtureParticle> water;
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 3; ++k) water.push_back({Vec3(0.1 + (i + 0.5) * l0, 0.0, (k + 0.5) * l0)});  // front at x = 0.2
  f.set_particles(water);
  f.add("neighbour/cell_list");
  f.add("mps/number_density");
  f.add("observe/front_arrival", "name = \"t_wall\"\nwall_x = 0.4\nwithin = 1.0");
  auto& pos = f.store().column<engine::Position>();
  const auto start = pos;
  auto at = [&](double t) {  // the block moves at 1 m/s: front x = 0.2 + t
    for (std::size_t i = 0; i < pos.size(); ++i) pos[i] = start[i] + Vec3(t, 0.0, 0.0);
    f.run(t);
    return f.observable("t_wall");
  };
  CHECK(std::isnan(at(0.0)));
  CHECK(std::isnan(at(0.1)));
  CHECK(at(0.2) == doctest::Approx(0.19).epsilon(1e-9));  // x = 0.39 m = wall_x - l0 at t = 0.19 s
  CHECK(at(0.3) == doctest::Approx(0.19).epsilon(1e-9));
}

// The profile at each listed time: per l0 column from x_min, the top of the water connected to
// the bed (the highest fluid particle + l0/2 before a vertical gap wider than max_gap), the bed
// where the column is dry. A blob of spray high above the water (it has neighbours enough, but
// a gap of 8 l0 below it) is not the surface.
TEST_CASE("Observers.surface_profile_is_the_top_of_the_water_column_connected_to_the_bed") {
  const double l0 = 0.01;
  floe_test::SystemFixture f(2, l0, "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-6\n[time]\nmax_velocity = 1.0\n");
  std::vector<floe_test::FixtureParticle> water;
  auto block = [&](int i0, int i1, int k0, int k1) {
    for (int i = i0; i < i1; ++i)
      for (int k = k0; k < k1; ++k) water.push_back({Vec3((i + 0.5) * l0, 0.0, (k + 0.5) * l0)});
  };
  block(0, 10, 0, 8);    // 8 cm deep over x in [0, 0.1]
  block(10, 20, 0, 3);   // 3 cm over [0.1, 0.2]; dry beyond
  block(2, 5, 15, 18);   // spray at z in [0.15, 0.18] over [0.02, 0.05]
  f.set_particles(water);
  f.add("neighbour/cell_list");
  f.add("mps/number_density");
  f.add("observe/surface_profile", "times = [0.5]\nx_min = 0.0\nx_max = 0.3");
  auto& tables = f.resources().get<engine::ObservedTables>().pending;
  f.run(0.4);
  CHECK(tables.empty());  // not yet
  f.run(0.5);
  REQUIRE(tables.size() == 1);
  CHECK(tables[0].file == "profile_0.50.csv");
  REQUIRE(tables[0].rows.size() == 30);
  for (std::size_t c = 0; c < 30; ++c) {
    const double expected = c < 10 ? 0.08 : c < 20 ? 0.03 : 0.0;
    CAPTURE(c);
    CHECK(tables[0].rows[c][0] == doctest::Approx((static_cast<double>(c) + 0.5) * l0).epsilon(1e-12));
    CHECK(tables[0].rows[c][1] == doctest::Approx(expected).epsilon(1e-12));
  }
  f.run(0.6);
  CHECK(tables.size() == 1);  // each time once
}
