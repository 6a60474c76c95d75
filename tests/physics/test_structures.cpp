// SPDX-License-Identifier: MIT
// Structures ([[structure]]) and the loads they record (couple/structure_loads), against the
// momentum the floes lose to them and the Hertz solution of the contact (docs/structures.md,
// "One floe against a pier").
#include "engine/core/error.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/scene/structure.hpp"
#include "tests/support/damped_hertz.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace {
using engine::as_size;

struct PierRun {
  double mass = 0, v_before = 0, v_after = 0;
  double max_pairs = 0, max_overlap_l0 = 0;
  double pairs_from_lattice = 0;  ///< the pier's front particles at the floe's heights
  std::map<std::string, double> observed;
};

/// dem_floe_pier_3d.toml stepped to its end in this process, with the largest number of pairs
/// in contact at any step and the pairs the lattice predicts for a flat-on contact.
PierRun run_pier_scene(const std::vector<std::string>& overrides = {}) {
  auto sim = floe_test::load_scene("dem_floe_pier_3d.toml", overrides);
  const auto& d = sim->scene();
  const auto& pier = systems::scene::structures(d).at(0);
  auto& bodies = sim->resources().get<engine::BodyStore>().bodies;
  const std::size_t floe = bodies.size() - 1;  // the floe is built after the structure
  REQUIRE(bodies[floe].label == "A");
  PierRun r;
  r.mass = bodies[floe].mass;
  r.v_before = bodies[floe].velocity.x();
  // The pier's particles nearest the floe (its front, smallest x) at the heights of the
  // floe's particles: each meets one floe face particle head-on, so they are the pairs.
  const auto pos = sim->store().column<engine::Position>();
  double front = 1e300, zlo = 1e300, zhi = -1e300;
  for (auto i : bodies[as_size(pier.body)].particles) front = std::min(front, pos[as_size(i)].x());
  for (auto i : bodies[floe].particles) zlo = std::min(zlo, pos[as_size(i)].z()), zhi = std::max(zhi, pos[as_size(i)].z());
  for (auto i : bodies[as_size(pier.body)].particles) {
    const auto& p = pos[as_size(i)];
    if (p.x() < front + 1e-9 && p.z() > zlo - 1e-9 && p.z() < zhi + 1e-9) r.pairs_from_lattice += 1;
  }
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    for (const auto& [n, v] : sim->diagnostics().values()) {
      if (n == "dem_pairs") r.max_pairs = std::max(r.max_pairs, v);
      if (n == "dem_max_overlap_l0") r.max_overlap_l0 = std::max(r.max_overlap_l0, v);
    }
  }
  sim->observe();
  for (const auto& [n, v] : sim->resources().get<engine::Observables>().values) r.observed[n] = v;
  r.v_after = bodies[floe].velocity.x();
  return r;
}

}  // namespace

// A floe of mass m thrown at speed v onto a pier with no gravity, no water and no damping:
// the only force is the contact. Two references.
//  * Momentum: the impulse the pier records from the floe, sum over the steps of its mean
//    contact force times dt, is the momentum the floe loses, m (v_before - v_after), to
//    round-off (the record sums the very pair forces, times the very sub-steps, that move the
//    floe). It fails if a sub-step's force goes unrecorded (about 1/100 of the impulse each).
//  * Hertz: N pairs meet flat-on (N counted from the lattice here: the pier's front column at
//    the floe's heights), each carrying m/N (Eq. 20's share), so the contact is one Hertz
//    spring of that mass: delta_max = (5 m_kl v^2 / (4 k_n))^(2/5), k_n = 4/3 E_kl sqrt(l0/2),
//    peak force N k_n delta_max^(3/2), t_c = 2.87 (m_kl^2 / (l_kl E_kl^2 v))^(1/5). The peak is
//    the floes' force at the sub-step where it was largest (the fluid step, 1.25e-4 s, is a
//    third of t_c); the sub-steps (t_c/100, Eq. 33) sample the crest to (pi/100)^2/8 ~ 1e-4
//    and shift the contact's start and end by up to a sub-step: 1 % for t_c. Bounds: 1 %
//    (peak, overlap) and 2 % (t_c, the DEM scenes' bound). An E_kl 10 % off moves the peak by
//    6 % (F ~ E^(2/5)), a mass share from N = 1 by a factor N^(3/5) = 5; the step's mean
//    force in place of the sub-step peak reads 405 N here (-9 %), and less at longer steps.
TEST_CASE("Structures.a_floe_thrown_at_a_pier_loads_it_with_the_momentum_it_loses_and_the_hertz_peak") {
  const auto r = run_pier_scene();
  const double v = r.v_before;
  const double n = r.pairs_from_lattice;
  const double e_kl = floe_test::hertz::kPpOnPlexiglass, l_kl = 0.0025, m_kl = r.mass / n;
  const double k_n = 4.0 / 3.0 * e_kl * std::sqrt(l_kl);
  const double delta = std::pow(5.0 * m_kl * v * v / (4.0 * k_n), 0.4);
  const double peak = n * k_n * std::pow(delta, 1.5);
  const double t_c = 2.87 * std::pow(m_kl * m_kl / (l_kl * e_kl * e_kl * v), 0.2);
  const double lost = r.mass * (r.v_before - r.v_after);
  const double impulse = r.observed.at("pier_impulse_fx_Ns");
  MESSAGE(fmt::format("floe at a pier: N = {} pairs (lattice) / {} (run); impulse {:.9g} N s, momentum lost {:.9g} N s ({:.2e}); "
                      "peak {:.5g} N (Hertz {:.5g} N, {:+.2f} %); t_c {:.5g} s (Hertz {:.5g} s, {:+.2f} %); overlap {:.5g} l0 "
                      "(Hertz {:.5g} l0); e = {:.4f}",
                      n, r.max_pairs, impulse, lost, impulse / lost - 1, r.observed.at("pier_peak_fx_N"), peak,
                      100 * (r.observed.at("pier_peak_fx_N") / peak - 1), r.observed.at("contact_time_s"), t_c,
                      100 * (r.observed.at("contact_time_s") / t_c - 1), r.max_overlap_l0, delta / 0.005, -r.v_after / v));
  REQUIRE(n > 4);  // a contact patch, not a point
  CHECK(r.max_pairs == n);
  CHECK(r.v_after < 0.0);  // it bounced
  CHECK(std::abs(impulse / lost - 1) < 1e-9);
  CHECK(std::abs(r.observed.at("pier_peak_fx_N") / peak - 1) < 0.01);
  CHECK(std::abs(r.max_overlap_l0 / (delta / 0.005) - 1) < 0.01);
  CHECK(std::abs(r.observed.at("contact_time_s") / t_c - 1) < 0.02);
}

// The series a user plots: structures.csv has a row a step with the pier's columns, the
// contact rows name the structure and the floe, and a run stopped half-way and resumed writes
// the same bytes as the run straight through.
TEST_CASE("Structures.the_load_series_has_a_row_a_step_and_resumes_byte_for_byte") {
  const std::string scene = std::string(FLOE_SOURCE_DIR) + "/scenes/dem_floe_pier_3d.toml";
  const std::string straight = floe_test::fresh_dir("pier_straight"), split = floe_test::fresh_dir("pier_split");
  auto r = floe_test::run_floe("run " + scene + " --out " + straight + " --set output.snapshots=false --threads 1");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  r = floe_test::run_floe("run " + scene + " --out " + split + " --set output.snapshots=false --set end_time=0.0104 --threads 1");
  REQUIRE(r.exit_code == 0);
  r = floe_test::run_floe("resume " + split + " --end-time 0.012 --threads 1");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string header = floe_test::read_file(straight + "/structures.csv").substr(0, 200);
  CHECK(header.rfind("step,t,pier_fx_water,pier_fy_water,pier_fz_water,pier_mx_water,pier_my_water,pier_mz_water,pier_fx_floes", 0) == 0);
  const auto rows = floe_test::read_columns(straight + "/structures.csv", {"step", "pier_fx_floes"});
  const auto steps = floe_test::read_columns(straight + "/diagnostics.csv", {"step"});
  CHECK(rows[0].back() == steps[0].back());  // one row a step, to the last
  CHECK(*std::max_element(rows[1].begin(), rows[1].end()) > 100.0);  // the impact is in it
  const auto contacts = floe_test::read_columns(straight + "/structure_contacts.csv", {"structure", "floe", "fx"});
  REQUIRE(!contacts[0].empty());
  CHECK(contacts[0].front() == 0.0);  // the first [[structure]]
  CHECK(contacts[1].front() == 0.0);  // the first floe
  for (const char* file : {"structures.csv", "structure_contacts.csv"}) {
    CAPTURE(file);
    CHECK(floe_test::read_file(split + "/" + file) == floe_test::read_file(straight + "/" + file));
  }
}

namespace {

/// A 2D dam break in a box whose bed and walls are structures (inside a tank that the water
/// never touches): every solid the water meets reports its load, so the loads and the water's
/// momentum must balance. Returns, for the right wall (hit by the surge) and for the bed,
/// the impulse it recorded over the run against what the momentum balance asks of it:
/// -(change of the water's momentum) + gravity's impulse - the other structures' impulses.
struct Balance {
  engine::Vec3 right_recorded = engine::Vec3::Zero(), right_balance = engine::Vec3::Zero();
  engine::Vec3 bed_recorded = engine::Vec3::Zero(), bed_balance = engine::Vec3::Zero();
};
Balance dam_break_in_a_box_of_structures(const std::vector<std::string>& overrides) {
  auto sim = floe_test::load_text(R"(dimension = 2
spacing = 0.01
end_time = 0.35
gravity = [0.0, -9.81]
[domain]
min = [-0.1, -0.1]
max = [0.9, 1.0]
[time]
max_velocity = 3.0
[[tank]]
min = [0.0, 0.0]
max = [0.8, 0.5]
[[structure]]
label = "bed"
size = [0.78, 0.04]
centre = [0.4, 0.02]
[[structure]]
label = "left"
size = [0.04, 0.4]
centre = [0.02, 0.24]
[[structure]]
label = "right"
size = [0.04, 0.4]
centre = [0.78, 0.24]
[[fluid_block]]
min = [0.04, 0.04]
max = [0.3, 0.3]
)",
                                  overrides);
  const auto& d = sim->scene();
  const auto& structures = systems::scene::structures(d);
  REQUIRE(structures.size() == 3);
  const auto fluid = sim->store().range(systems::ParticleKind::Fluid);
  const double m = 1000.0 * 0.01 * 0.01;  // per metre of depth
  const auto& vel = sim->store().column<engine::Velocity>();
  auto momentum = [&] {
    engine::Vec3 p = engine::Vec3::Zero();
    for (auto i = fluid.begin; i < fluid.end; ++i) p += m * vel[as_size(i)];
    return p;
  };
  const engine::Vec3 weight = m * static_cast<double>(fluid.size()) * engine::Vec3(0.0, 0.0, -9.81);
  const engine::Vec3 p0 = momentum();
  std::vector<engine::Vec3> impulse(3, engine::Vec3::Zero());
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    const auto& record = sim->resources().get<systems::StructureLoadRecord>().structures;
    for (std::size_t s = 0; s < 3; ++s) impulse[s] += (record[s].water_force + record[s].floes_force) * clock.dt;
  }
  // The water's momentum changes by gravity's impulse and minus what it gives the solids.
  const engine::Vec3 given = weight * clock.time - (momentum() - p0);  // = sum of the structures' impulses
  Balance b;
  b.bed_recorded = impulse[0], b.right_recorded = impulse[2];
  b.bed_balance = given - impulse[1] - impulse[2];
  b.right_balance = given - impulse[0] - impulse[1];
  return b;
}

}  // namespace

// The momentum balance of the issue: in a closed box, what the solids take is what the water
// loses, with gravity's share: sum over the solids of the impulse = M g T - (P(T) - P(0)).
// The box's bed and walls are structures, so every load is recorded; the dam break sends a
// surge into the right wall. With the conservative pair form the water feels the walls through
// pair forces whose reaction the structures take (couple/pressure_force), and the mismatch
// left is the viscous exchange with the walls, which no solid takes (shear is neglected, as in
// the paper): nu |u| / l0^2 ~ 1e-6 x 1 / 1e-4 = 1e-2 m/s^2 against g, about 1e-3 of the loads.
// The bound is the issue's 2 %. It fails by 24 % on the right wall when the structures do not
// take the momentum the collision model exchanges (collision_reaction = false): a load gone
// missing. With Eq. 18 and the face sum (floe's default form) the water's momentum is not
// conserved by Eq. 18 itself (tests/physics/test_action_reaction.cpp), so the balance cannot
// close (8-13 % here); docs/structures.md, "Momentum balance", reports both.
TEST_CASE("Structures.the_loads_of_the_solids_a_dam_break_meets_balance_the_waters_momentum") {
  const std::string conservative = "system.mps/pressure_gradient.form=\"conservative\"";
  const auto error = [](double recorded, double balance) { return recorded / balance - 1; };
  const Balance pairs = dam_break_in_a_box_of_structures({conservative});
  const Balance no_collisions =
      dam_break_in_a_box_of_structures({conservative, "system.couple/pressure_force.collision_reaction=false"});
  const Balance eq18 = dam_break_in_a_box_of_structures({});
  for (const auto& [what, b] : {std::pair{"conservative pair form", pairs}, std::pair{"the same without the collisions' reaction", no_collisions},
                                std::pair{"Eq. 18 + face sum", eq18}})
    MESSAGE(fmt::format("{}: right wall x impulse {:.6g} N s/m, balance {:.6g} ({:+.3f} %); bed z impulse {:.6g}, balance {:.6g} "
                        "({:+.3f} %)",
                        what, b.right_recorded.x(), b.right_balance.x(), 100 * error(b.right_recorded.x(), b.right_balance.x()),
                        b.bed_recorded.z(), b.bed_balance.z(), 100 * error(b.bed_recorded.z(), b.bed_balance.z())));
  REQUIRE(pairs.right_recorded.x() > 5.0);  // the surge hit the wall
  CHECK(std::abs(error(pairs.right_recorded.x(), pairs.right_balance.x())) < 0.02);
  CHECK(std::abs(error(pairs.bed_recorded.z(), pairs.bed_balance.z())) < 0.02);
  CHECK(std::abs(error(no_collisions.right_recorded.x(), no_collisions.right_balance.x())) > 0.02);
}

namespace {
/// The damped Hertz contact of one pair carrying m_kl (Eq. 19: m x'' = -k_n x^1.5 - c_n x^0.25 x',
/// c_n = xi_n sqrt(6 m_kl E_kl sqrt(l_kl))), integrated here by RK4 at t_c / 20,000 from the
/// impact speed v: its duration and the largest force of N such pairs.
struct HertzContact {
  double duration = 0, peak = 0;
};
HertzContact damped_hertz(double m_kl, double modulus, double l_kl, double xi, double v, double pairs) {
  const double k = 4.0 / 3.0 * modulus * std::sqrt(l_kl), c = xi * std::sqrt(6.0 * m_kl * modulus * std::sqrt(l_kl));
  const double scale = 2.87 * std::pow(m_kl * m_kl / (l_kl * modulus * modulus * v), 0.2);
  const double h = scale / 20000.0;
  auto force = [&](double x, double u) { return x > 0 ? -k * std::pow(x, 1.5) - c * std::pow(x, 0.25) * u : 0.0; };
  double x = 0, u = v, t = 0;
  HertzContact r;
  do {
    const double a1 = force(x, u) / m_kl, b1 = u;
    const double a2 = force(x + 0.5 * h * b1, u + 0.5 * h * a1) / m_kl, b2 = u + 0.5 * h * a1;
    const double a3 = force(x + 0.5 * h * b2, u + 0.5 * h * a2) / m_kl, b3 = u + 0.5 * h * a2;
    const double a4 = force(x + h * b3, u + h * a3) / m_kl, b4 = u + h * a3;
    x += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4), u += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4), t += h;
    r.peak = std::max(r.peak, -pairs * force(x, u));
  } while (x > 0 && t < 10 * scale);
  r.duration = t;
  return r;
}
}  // namespace

// The floe of scenes/pier_floe_impact_3d.toml (at 1 cm here) carried onto the pier through still
// water. The contact is far shorter than the fluid step, so the water's force is held over its
// sub-steps and the contact is the damped Hertz contact of the floe's mass and the speed of
// its first touch, shared by the pairs in contact (counted by the run: the floe heaves and
// rocks, so which of its particles meet the pier's is not fixed by the lattice as in the dry
// scene). The contact time is held to 5 %: measured -2.7 % here and -2.9 % at 5 mm; t_c goes
// as m_kl^(2/5), and the floe meets the pier a little off its centre of mass (it rocks), which
// lowers the mass the contact stops; a mass share from the wrong number of pairs (1 instead of
// 2) moves t_c by 32 %. The peak is not held: the central-impact reference is 23 % below it
// here and 21 % above it at 5 mm (docs/structures.md, "One floe against a pier").
TEST_CASE("Structures.a_floe_carried_onto_a_pier_through_water_hits_it_as_hertz_says") {
  auto sim = floe_test::load_scene("pier_floe_impact_3d.toml", {"spacing=0.01", "end_time=0.2", "output.snapshots=false"});
  auto& bodies = sim->resources().get<engine::BodyStore>().bodies;
  const std::size_t floe = bodies.size() - 1;
  REQUIRE(bodies[floe].label == "F1");
  double pairs = 0;
  auto& clock = sim->resources().get<engine::Clock>();
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    pairs = std::max(pairs, sim->diagnostics().get("dem_pairs", 0.0));
  }
  sim->observe();
  std::map<std::string, double> o;
  for (const auto& [n, v] : sim->resources().get<engine::Observables>().values) o[n] = v;
  const auto& log = sim->resources().get<systems::ContactLog>().bodies[floe];
  REQUIRE(log.contacts_begun > 0);
  const double v = log.velocity_before.x();
  const double e_kl = 1.0 / ((1 - 0.2 * 0.2) / 3.0e10 + (1 - 0.4 * 0.4) / 3.3e9);  // ice on concrete
  const HertzContact ref = damped_hertz(bodies[floe].mass / pairs, e_kl, 0.005, 0.05, v, pairs);
  MESSAGE(fmt::format("floe onto the pier in water (1 cm): first touch at {:.4f} m/s, {} pairs; t_c {:.4g} s (damped Hertz {:.4g} s, "
                      "{:+.1f} %), peak {:.4g} N (damped Hertz {:.4g} N, {:+.1f} %), impulse {:.4g} N s, rebound {:.3f}; the water's "
                      "largest push on the pier {:.3g} N",
                      v, pairs, o.at("contact_time_s"), ref.duration, 100 * (o.at("contact_time_s") / ref.duration - 1),
                      o.at("pier_peak_fx_N"), ref.peak, 100 * (o.at("pier_peak_fx_N") / ref.peak - 1), o.at("pier_impulse_fx_Ns"),
                      o.at("rebound_ratio"), o.at("pier_water_peak_fx_N")));
  CHECK(v > 0.05);  // the floe arrives, slowed by the water from its 0.3 m/s
  CHECK(std::abs(o.at("contact_time_s") / ref.duration - 1) < 0.05);
}

namespace {
const char* kFieldScene = R"(dimension = 3
spacing = 0.01
end_time = 0.01
solver = "dem"
[time]
dt = 1.25e-4
[domain]
min = [-0.1, -0.1, -0.1]
max = [2.1, 1.1, 0.3]
[[tank]]
min = [0.0, 0.0, 0.0]
max = [2.0, 1.0, 0.2]
material = "wall"
[[floe_field]]
count = 300
region_min = [0.0, 0.0]
region_max = [2.0, 1.0]
size = [0.05, 0.05, 0.04]
length_min = 0.03
thickness_min = 0.03
bottom_z = 0.0
density = 900.0
material = "ice"
seed = 7
[material.wall]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.4
[material.ice]
youngs_modulus = 3.3e9
poisson_ratio = 0.4
friction = 0.4
)";
}  // namespace

// A floe field: `count` floes of edges 3-5 cm and thickness 3-4 cm on the 1 cm lattice, placed
// at random on a 2 x 1 m bed. Every floe is a whole number of particles within its ranges, no
// two circumscribed circles (plus min_gap) overlap, every floe lies in the region and rests on
// the bed, the seed fixes the field and another seed moves it, and every size occurs.
TEST_CASE("Structures.a_floe_field_places_its_floes_apart_within_their_sizes_from_its_seed") {
  auto field = [](const std::vector<std::string>& over) {
    auto sim = floe_test::load_text(kFieldScene, over);
    std::vector<std::array<double, 5>> f;  // x, y, z, edge, thickness
    for (const auto& b : sim->resources().get<engine::BodyStore>().bodies) {
      if (b.motion != engine::BodyMotion::Free) continue;
      const auto off = sim->store().column<engine::BodyOffset>();
      engine::Vec3 lo = engine::Vec3::Constant(1e300), hi = -lo;
      for (auto i : b.particles) lo = lo.cwiseMin(off[as_size(i)]), hi = hi.cwiseMax(off[as_size(i)]);
      f.push_back({b.com.x(), b.com.y(), b.com.z(), hi.x() - lo.x() + 0.01, hi.z() - lo.z() + 0.01});
    }
    return f;
  };
  const auto a = field({}), again = field({}), other = field({"floe_field.0.seed=8"});
  REQUIRE(a.size() == 300);
  CHECK(a == again);
  CHECK(a != other);
  std::map<long, int> edges, thicknesses;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& f = a[i];
    edges[std::lround(f[3] / 0.01)]++, thicknesses[std::lround(f[4] / 0.01)]++;
    const double r = f[3] / std::sqrt(2.0);  // half the diagonal of the square plan
    CHECK(f[0] - r > -1e-9);
    CHECK(f[0] + r < 2.0 + 1e-9);
    CHECK(f[2] - 0.5 * f[4] == doctest::Approx(0.0).epsilon(1e-9));  // on the bed
    for (std::size_t j = 0; j < i; ++j) {
      const double rj = a[j][3] / std::sqrt(2.0);
      CHECK(std::hypot(f[0] - a[j][0], f[1] - a[j][1]) >= r + rj + 0.005 - 1e-9);
    }
  }
  CHECK(edges.size() == 3);  // 3, 4 and 5 particles
  CHECK(thicknesses.size() == 2);
  CHECK(edges.begin()->first == 3);
  CHECK(edges.rbegin()->first == 5);
  // More floes than fit: refused, saying how many did.
  CHECK_THROWS_WITH_AS(floe_test::load_text(kFieldScene, {"floe_field.0.count=2000"}), doctest::Contains("of the 2000 floes fit in the region"),
                       engine::SceneError);
}
