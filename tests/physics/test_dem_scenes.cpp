// SPDX-License-Identifier: MIT
// The dry DEM scenes of scenes/ as shipped, against closed forms: the drop and the head-on
// collision (t_c within 2 %, rebound within 0.02 of the damped-Hertz relation, see
// tests/systems/test_dem_contact.cpp for the reference) and the 3 x 3 array at rest for 2 s.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/register_builtin.hpp"
#include "tests/support/damped_hertz.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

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

namespace {
/// The 100-floe pile over its first 0.2 s with a test system `Probe` in the sub-cycle's inner
/// graph (`inner`: the inner systems in order, the probe among them).
template <class Probe>
std::unique_ptr<engine::Simulation> pile_with_probe(const char* what, const std::string& inner) {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  registry.add<Probe>(what);
  return std::make_unique<engine::Simulation>(std::string(FLOE_SOURCE_DIR) + "/scenes/dem_pile_3d.toml",
                                              std::vector<std::string>{"end_time=0.2", "system.dem/subcycle.systems=" + inner},
                                              registry);
}
}  // namespace

// Eq. 33 at every sub-step of the pile of 100 tumbling floes, recomputed from the particles.
//
// Two things move the bound inside a step. Bodies leave their search skin and the rebuilt
// candidates hold faster or lighter contacts than the step started with (before the sub-cycle
// planned N_dt again, 5 steps of the pile's first 0.11 s ran up to 1.34 times the bound). And a
// contact speeds up while it touches: a corner pivoting on the box wall went from 0.24 to
// 0.38 m/s in 15 sub-steps, and with the plan taken at the step's start those sub-steps ran up
// to 1.11 times the bound of the contact as it was (before dem/contact_force bounded the pairs
// in contact at each sub-step for the next one; this test failed then with 1.109).
//
// The probe runs first in the sub-cycle's inner graph, so it sees the state each sub-step
// starts from. It finds the floe-wall particles k of each floe p within l0 (centre to centre)
// of a wall particle of another body q (each floe pair once) and takes, per body pair in
// contact, Eq. 33's t_c = 2.87 ((m*/N)^2 / (l0/2 E_kl^2 v))^(1/5): N those particles, m* the
// reduced mass (the floe's against a wall), E_kl from Table 3's moduli, v the fastest
// |u_k - u_l| with l the nearest particle of q (at least the scene's 1 mm/s floor). A sub-step
// is planned before it runs, so its reference speed is the one the contact had at the sub-step
// before (in the same fluid step; a contact that begins now takes its speed now, which the
// step's plan predicts). The code counts pairs by tile distance (never more than the centre
// distance) and the speed over every partner within reach, so its bound is at most this one:
// dt_s <= t_c / 100 here is a necessary condition, computed apart from the code's bound.
//
// The particles near k are taken from the contact candidates' lists (a grid search of its own at
// every sub-step would cost the probe ten times the run); at every 50th sub-step the probe also
// searches a grid of its own and requires the same contacts, so a candidate list that missed a
// touching particle fails the test too.
namespace {
using ContactMap = std::map<std::pair<long, long>, std::pair<long, double>>;  // (p, q) -> (N, fastest)

struct Eq33Record {
  static constexpr std::string_view kName = "test_eq33_record";
  double worst = 0.0;      ///< largest dt_s / (t_c / 100) at the reference speeds
  double worst_now = 0.0;  ///< the same at the speeds the sub-step starts with (for the message)
  long substeps_in_contact = 0, grid_checks = 0, grid_mismatches = 0;
};

class Eq33Probe final : public engine::SystemBase<Eq33Probe> {
 public:
  static constexpr std::string_view kName = "test/eq33_probe";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit Eq33Probe(engine::SystemArgs& a) : l0_(a.scene.spacing) {}
  void declare(engine::AccessList& a) const override {
    a.read<engine::Position>().read<engine::Velocity>().read<engine::Kind>().read<engine::BodyId>();
    a.read<engine::BodyStore>().read<systems::DemSubStep>().read<systems::ContactCandidates>().write<Eq33Record>();
  }
  void run(engine::StepContext& ctx) override {
    const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
    const auto& sub = ctx.resource<systems::DemSubStep>();
    auto& out = ctx.resource_mut<Eq33Record>();
    const ContactMap contacts = from_candidates(ctx);
    if (++calls_ % 50 == 0) {
      ++out.grid_checks;
      const ContactMap by_grid = from_grid(ctx);
      bool same = by_grid.size() == contacts.size();
      for (const auto& [pq, rec] : by_grid) {
        const auto it = contacts.find(pq);
        same = same && it != contacts.end() && it->second.first == rec.first && it->second.second == rec.second;
      }
      out.grid_mismatches += same ? 0 : 1;
    }
    if (sub.of_step == 0) speed_before_.clear();  // a new fluid step: planned from this state
    const double pp = 1.0 / (2 * (1 - 0.40 * 0.40) / 3.3e9);  // Table 3: polypropylene on polypropylene
    const double pp_plexi = 1.0 / ((1 - 0.37 * 0.37) / 1.0e9 + (1 - 0.40 * 0.40) / 3.3e9);
    double bound = 1e300, bound_now = 1e300;
    for (const auto& [pq, rec] : contacts) {
      const auto& bp = bodies[static_cast<std::size_t>(pq.first)];
      const auto& bq = bodies[static_cast<std::size_t>(pq.second)];
      const bool free = bq.motion == engine::BodyMotion::Free;
      const double reduced = free ? bp.mass * bq.mass / (bp.mass + bq.mass) : bp.mass;
      const double m_kl = reduced / static_cast<double>(rec.first), e = free ? pp : pp_plexi;
      auto t_c = [&](double v) { return 2.87 * std::pow(m_kl * m_kl / (0.5 * l0_ * e * e * std::max(v, 1e-3)), 0.2); };
      const auto before = speed_before_.find(pq);
      bound = std::min(bound, t_c(before != speed_before_.end() ? before->second : rec.second) / 100.0);
      bound_now = std::min(bound_now, t_c(rec.second) / 100.0);
    }
    speed_before_.clear();
    for (const auto& [pq, rec] : contacts) speed_before_[pq] = rec.second;
    if (contacts.empty()) return;
    out.worst = std::max(out.worst, sub.dt / bound);
    out.worst_now = std::max(out.worst_now, sub.dt / bound_now);
    ++out.substeps_in_contact;
  }

 private:
  /// Adds k's contact with body q if its nearest particle l of q lies within l0.
  void add(ContactMap& m, long p, long q, double nearest, std::size_t k, std::size_t l, std::span<const engine::Vec3> vel) const {
    if (nearest >= l0_) return;
    auto& rec = m[{p, q}];
    rec.first += 1;
    rec.second = std::max(rec.second, (vel[k] - vel[l]).norm());
  }

  ContactMap from_candidates(const engine::StepContext& ctx) const {
    const auto pos = ctx.read<engine::Position>();
    const auto vel = ctx.read<engine::Velocity>();
    const auto& cand = ctx.resource<systems::ContactCandidates>();
    ContactMap m;
    for (const auto& sl : cand.slots) {
      const auto k = static_cast<std::size_t>(sl.k);
      double nearest = 1e300;
      std::size_t at = 0;
      for (auto x = sl.first; x < sl.last; ++x) {
        const auto l = static_cast<std::size_t>(cand.partners[static_cast<std::size_t>(x)]);
        const double d = (pos[k] - pos[l]).norm();
        if (d < nearest) nearest = d, at = l;
      }
      add(m, sl.body_k, sl.body_q, nearest, k, at, vel);
    }
    return m;
  }

  ContactMap from_grid(const engine::StepContext& ctx) const {
    const auto pos = ctx.read<engine::Position>();
    const auto vel = ctx.read<engine::Velocity>();
    const auto kind = ctx.read<engine::Kind>();
    const auto body = ctx.read<engine::BodyId>();
    const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
    auto is_wall = [&](std::size_t i) {
      const auto k = static_cast<systems::ParticleKind>(kind[i]);
      return k == systems::ParticleKind::Wall || k == systems::ParticleKind::FloeWall;
    };
    auto cell_of = [&](const engine::Vec3& r) {
      return std::array<long, 3>{std::lround(std::floor(r.x() / l0_)), std::lround(std::floor(r.y() / l0_)),
                                 std::lround(std::floor(r.z() / l0_))};
    };
    auto key = [](long x, long y, long z) { return (x + 1000) * 4000000 + (y + 1000) * 2000 + (z + 1000); };
    std::vector<std::pair<long, std::size_t>> cells;  // wall particles by cell of side l0
    for (std::size_t i = 0; i < pos.size(); ++i)
      if (is_wall(i)) {
        const auto c = cell_of(pos[i]);
        cells.emplace_back(key(c[0], c[1], c[2]), i);
      }
    std::sort(cells.begin(), cells.end());
    ContactMap m;
    std::map<long, std::pair<double, std::size_t>> nearest;  // q -> (distance, l)
    for (std::size_t k = 0; k < pos.size(); ++k) {
      if (static_cast<systems::ParticleKind>(kind[k]) != systems::ParticleKind::FloeWall) continue;
      const long p = body[k];
      nearest.clear();
      const auto c = cell_of(pos[k]);
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const long at = key(c[0] + dx, c[1] + dy, c[2] + dz);
            for (auto it = std::lower_bound(cells.begin(), cells.end(), std::pair<long, std::size_t>{at, 0});
                 it != cells.end() && it->first == at; ++it) {
              const std::size_t l = it->second;
              const long q = body[l];
              if (q == p || (bodies[static_cast<std::size_t>(q)].motion == engine::BodyMotion::Free && q < p)) continue;  // floe pairs once
              const double d = (pos[k] - pos[l]).norm();
              auto& best = nearest.try_emplace(q, 1e300, l).first->second;
              if (d < best.first) best = {d, l};
            }
          }
      for (const auto& [q, best] : nearest) add(m, p, q, best.first, k, best.second, vel);
    }
    return m;
  }

  double l0_;
  long calls_ = 0;
  std::map<std::pair<long, long>, double> speed_before_;  ///< per body pair in contact at the sub-step before
};
}  // namespace

TEST_CASE("DemScenes.pile_subcycle_keeps_eq33_recomputed_from_the_particles_at_every_sub_step") {
  auto sim = pile_with_probe<Eq33Probe>("Eq. 33 recomputed from the particles at each sub-step (test)",
                                        R"(["test/eq33_probe", "dem/contact_force", "dem/rigid_integrate"])");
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
  const auto& probe = sim->resources().get<Eq33Record>();
  MESSAGE(fmt::format("pile, 0.2 s: {} steps in contact, {} re-plans inside a step; largest dt_s / Eq. 33 bound: {:.6f} (the "
                      "code's), {:.6f} (recomputed from the particles over {} sub-steps in contact; {:.6f} at the speeds the "
                      "sub-step starts with); {} grid searches, {} of them with other contacts than the candidates give",
                      steps_in_contact, replans, worst, probe.worst, probe.substeps_in_contact, probe.worst_now, probe.grid_checks,
                      probe.grid_mismatches));
  CHECK(steps_in_contact > 10);
  CHECK(replans > 0.0);  // the cases this test is about happened
  CHECK(probe.substeps_in_contact > 1000);
  CHECK(probe.grid_checks > 100);
  CHECK(probe.grid_mismatches == 0);  // the candidates held every particle in contact
  CHECK(probe.worst <= 1.0 + 1e-9);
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
  auto sim = pile_with_probe<SubStepProbe>("records the pairs in contact at each sub-step (test)",
                                           R"(["dem/contact_force", "dem/rigid_integrate", "test/substep_probe"])");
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

