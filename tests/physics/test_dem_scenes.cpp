// SPDX-License-Identifier: MIT
// The dry DEM scenes of scenes/ as shipped, against closed forms: the drop and the head-on
// collision (t_c within 2 %, rebound within 0.02 of the damped-Hertz relation, see
// tests/systems/test_dem_contact.cpp for the reference) and the 3 x 3 array at rest for 2 s.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/register_builtin.hpp"
#include "tests/support/damped_hertz.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

namespace {
constexpr double kL0 = 0.005;
using floe_test::hertz::kE;
using floe_test::hertz::kPpOnPlexiglass;
using floe_test::hertz::kPpOnPp;

double hertz_time(double m_kl, double modulus, double v) { return floe_test::hertz::contact_time(m_kl, modulus, v, kL0); }

// The references: a floe landing flat on N face pairs (N counted here from the floe's lattice,
// not taken from the code) is a body on N parallel Hertz springs, m* x'' = -N k_n x^1.5, which
// is one pair carrying m*/N: t_c = 2.87 ((m*/N)^2 / (l_kl E_kl^2 v))^(1/5) times the damping's
// tau(alpha)/tau(0). t_c goes as E_kl^(-2/5): an E_kl 10 % off moves it by 3.9 %, a mass share
// 10 % off by 4 %. The bound, 2 %, is twice the timing resolution (the contact starts and ends
// inside a sub-step, and Eq. 33 gives >= 100 of them: <= 1 %); measured +0.55 % (drop) and
// -0.23 % (head-on). It failed with E_kl taken 10 % high in systems/common/material.cpp
// (-4.04 % and -4.34 %), which the 5 % bound used before let pass.
constexpr double kContactTimeBound = 0.02;

/// Particles of body `b` on its face whose outward normal is +axis (sign > 0) or -axis.
double face_particles(engine::Simulation& sim, std::size_t b, int axis, double sign) {
  const auto& body = sim.resources().get<engine::BodyStore>().bodies[b];
  const auto off = sim.store().column<engine::BodyOffset>();
  double extreme = -1e300;
  for (auto i : body.particles) extreme = std::max(extreme, sign * off[static_cast<std::size_t>(i)][axis]);
  double n = 0;
  for (auto i : body.particles) n += sign * off[static_cast<std::size_t>(i)][axis] > extreme - 1e-9 ? 1 : 0;
  return n;
}

std::map<std::string, double> observables(engine::Simulation& sim) {
  auto& clock = sim.resources().get<engine::Clock>();
  while (clock.time < clock.end_time - 1e-12) sim.step();
  sim.observe();
  std::map<std::string, double> m;
  for (const auto& [n, v] : sim.resources().get<engine::Observables>().values) m[n] = v;
  return m;
}
}  // namespace

TEST_CASE("DemScenes.drop_rebound_and_contact_time_match_damped_hertz") {
  auto sim = floe_test::load_scene("dem_drop_3d.toml");
  const auto& floe = sim->resources().get<engine::BodyStore>().bodies.back();
  const double mass = floe.mass;  // 868 kg/m^3 x the floe's volume on the lattice
  const double pairs = face_particles(*sim, 1, 2, -1.0);  // lands flat on its bottom face
  const auto o = observables(*sim);
  // Impact speed after the 2 cm fall (the symplectic-Euler error of the fall, ~ g dt / 2 =
  // 0.6 mm/s, is negligible).
  const double v = std::sqrt(2 * 9.81 * 0.02), t_c = hertz_time(mass / pairs, kPpOnPlexiglass, v);
  MESSAGE(fmt::format("drop: e = {:.4f} (damped Hertz {:.4f}), t_c = {:.4e} s (Hertz {:.4e} s, {:+.2f} %)", o.at("rebound_ratio"), kE,
                      o.at("contact_time_s"), t_c, 100 * (o.at("contact_time_s") / t_c - 1)));
  CHECK(std::abs(o.at("rebound_ratio") - kE) < 0.02);
  CHECK(std::abs(o.at("contact_time_s") / t_c - 1) < kContactTimeBound);
}

TEST_CASE("DemScenes.head_on_collision_rebound_and_contact_time_match_damped_hertz") {
  auto sim = floe_test::load_scene("dem_head_on_3d.toml");
  const double mass = sim->resources().get<engine::BodyStore>().bodies.back().mass;
  const double pairs = face_particles(*sim, 1, 0, 1.0);  // A's +x face meets B's -x face
  const auto o = observables(*sim);
  // Reduced mass m/2, v_rel = 1 m/s.
  const double t_c = hertz_time(0.5 * mass / pairs, kPpOnPp, 1.0);
  MESSAGE(fmt::format("head-on: e = {:.4f} (damped Hertz {:.4f}), t_c = {:.4e} s (Hertz {:.4e} s, {:+.2f} %)", o.at("rebound_ratio"),
                      kE, o.at("contact_time_s"), t_c, 100 * (o.at("contact_time_s") / t_c - 1)));
  CHECK(std::abs(o.at("rebound_ratio") - kE) < 0.02);
  CHECK(std::abs(o.at("contact_time_s") / t_c - 1) < kContactTimeBound);
}

TEST_CASE("DemScenes.array9_rests_for_2_s_without_creep_or_energy_gain") {
  auto sim = floe_test::load_scene("dem_array9_rest_3d.toml");
  REQUIRE(sim->scene().end_time == 2.0);
  double weight_l0 = 0;
  for (const auto& b : sim->resources().get<engine::BodyStore>().bodies) weight_l0 += b.mass * 9.81 * kL0;
  const auto s = floe_test::run_and_observe(*sim, 0.01);
  const double drift = s.values.at("max_drift_m").back(), gain = s.values.at("energy_gain_J").back();
  MESSAGE(fmt::format("3 x 3 array, 2 s: max drift {:.3e} m = {:.2e} l0, energy gain {:.3e} J = {:.2e} M g l0", drift, drift / kL0, gain,
                      gain / weight_l0));
  // The settling under the weight is delta = (m g / (N k_n))^(2/3) ~ 0.2 um; creeping at even
  // 1e-5 m/s would give 2e-5 m = 0.004 l0 in 2 s, so 0.01 l0 separates rest from creep.
  CHECK(drift < 0.01 * kL0);
  // Contacts only store (elastic) or dissipate energy: the floes' mechanical energy may not
  // rise above its start; allow a thousandth of lifting the array by one spacing.
  CHECK(gain < 1e-3 * weight_l0);
}

TEST_CASE("DemScenes.dry_scene_builds_no_fluid_task_and_writes_the_body_series") {
  auto sim = floe_test::load_scene("dem_head_on_3d.toml");
  for (const auto& n : sim->system_names()) CHECK(n.rfind("mps/", 0) == std::string::npos);
  const std::string out = floe_test::write_temp("keep", "") + "_run";
  const auto r = floe_test::run_floe("run " + std::string(FLOE_SOURCE_DIR) + "/scenes/dem_head_on_3d.toml --out " + out +
                                     " --set end_time=0.01 --set output.every=0.005");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream csv(out + "/bodies.csv");
  std::string header, row;
  std::getline(csv, header);
  CHECK(header == "t,body,label,x,y,z,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,fhx,fhy,fhz,fcx,fcy,fcz");
  int rows = 0;
  while (std::getline(csv, row)) ++rows;
  CHECK(rows == 2 * 3);  // two floes at t = 0, 0.005, 0.01
  const auto x = floe_test::read_columns(out + "/bodies.csv", {"t", "x", "vx"});
  CHECK(x[1][0] == doctest::Approx(0.1025));  // A starts where the scene puts it
  CHECK(x[2][0] == doctest::Approx(0.5));
  CHECK(std::ifstream(out + "/bodies.h5").good());
  // The run summary states the process's peak memory: more than the particles' positions alone.
  std::ifstream summary(out + "/summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  const auto at = text.find("\"peak_rss_bytes\": ");
  REQUIRE(at != std::string::npos);
  const double rss = std::stod(text.substr(at + 18));
  CHECK(rss > 24.0 * static_cast<double>(sim->store().size()));
}

// Eq. 33 at every sub-step, also when the candidates are rebuilt inside the cycle: in the pile of
// 100 floes, bodies leave their search skin in mid-step and the new candidates hold faster or
// lighter contacts than the step started with. The sub-cycle then plans N_dt again over the rest
// of the step. Before it did, dt_s stayed at the step's first plan: in the first 0.11 s of this
// pile 5 steps ran up to 1.34 times the Eq. 33 bound (164 steps in the whole 1 s run).
TEST_CASE("DemScenes.pile_subcycle_keeps_eq33_when_the_candidates_change_inside_the_step") {
  auto sim = floe_test::load_scene("dem_pile_3d.toml", {"end_time=0.2"});
  auto& clock = sim->resources().get<engine::Clock>();
  double worst = 0.0, replans = 0.0;
  long steps_in_contact = 0;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    const double ratio = sim->diagnostics().get("dem_eq33_ratio", -1.0);
    REQUIRE(ratio >= 0.0);
    worst = std::max(worst, ratio);
    replans += sim->diagnostics().get("dem_replans", 0.0);
    steps_in_contact += sim->diagnostics().get("dem_pairs", 0.0) > 0.0;
  }
  MESSAGE(fmt::format("pile, 0.2 s: {} steps in contact, {} re-plans inside a step, largest dt_s / Eq. 33 bound {:.6f}",
                      steps_in_contact, replans, worst));
  CHECK(steps_in_contact > 10);
  CHECK(replans > 0.0);  // the case this test is about happened
  CHECK(worst <= 1.0 + 1e-9);
}

// The step's contact diagnostics cover every sub-step, also across a re-plan. A probe in the
// sub-cycle's inner graph, after dem/contact_force, records the pairs in contact at each
// sub-step; `dem_pairs` must be the largest of them over the whole fluid step. Before the
// re-plan kept them, a re-plan restarted the sub-step index at 0 and dem/contact_force reset
// the step's maxima there, so the sub-steps before it were lost (this test failed then: 7 of
// the pile's 20 re-planned steps in 0.2 s reported fewer pairs than they had).
namespace {
struct SubStepPairs {
  static constexpr std::string_view kName = "test_substep_pairs";
  long step_max = 0;
};
class SubStepProbe final : public engine::SystemBase<SubStepProbe> {
 public:
  static constexpr std::string_view kName = "test/substep_probe";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit SubStepProbe(engine::SystemArgs&) {}
  void declare(engine::AccessList& a) const override {
    a.read<systems::ContactLog>().read<systems::DemSubStep>().write<SubStepPairs>();
  }
  void run(engine::StepContext& ctx) override {
    auto& probe = ctx.resource_mut<SubStepPairs>();
    if (ctx.resource<systems::DemSubStep>().of_step == 0) probe.step_max = 0;
    probe.step_max = std::max(probe.step_max, ctx.resource<systems::ContactLog>().active_pairs);
  }
};
}  // namespace

TEST_CASE("DemScenes.step_contact_diagnostics_cover_the_sub_steps_before_a_re_plan") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  registry.add<SubStepProbe>("records the pairs in contact at each sub-step (test)");
  auto sim = std::make_unique<engine::Simulation>(
      std::string(FLOE_SOURCE_DIR) + "/scenes/dem_pile_3d.toml",
      std::vector<std::string>{"end_time=0.2",
                               R"(system.dem/subcycle.systems=["dem/contact_force", "dem/rigid_integrate", "test/substep_probe"])"},
      registry);
  auto& clock = sim->resources().get<engine::Clock>();
  long replanned_steps = 0, mismatches = 0;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    const long recorded = static_cast<long>(sim->diagnostics().get("dem_pairs", -1.0));
    const long largest = sim->resources().get<SubStepPairs>().step_max;
    if (sim->diagnostics().get("dem_replans", 0.0) > 0) ++replanned_steps;
    if (recorded != largest) {
      ++mismatches;
      MESSAGE(fmt::format("t = {:.5f} s: dem_pairs {} but {} pairs at one of its sub-steps", clock.time, recorded, largest));
    }
  }
  MESSAGE(fmt::format("pile, 0.2 s: {} steps re-planned inside the step", replanned_steps));
  CHECK(replanned_steps > 0);  // the case this test is about happened
  CHECK(mismatches == 0);
}
