// SPDX-License-Identifier: MIT
// The cheap cases of the stability suite (scenes/stability/suite.toml, docs/stability.md), run
// as a user runs them: the floe executable on a scene with --set overrides. Each asserts the
// outcome the suite expects (finishes / is refused with a message naming the key) and the
// physical bounds the case exists to guard.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

namespace {

std::string source(const std::string& rel) { return std::string(FLOE_SOURCE_DIR) + "/" + rel; }

std::map<std::string, double> observables(const std::string& dir) { return floe_test::summary_observables(dir); }

/// Largest value of a diagnostics.csv column; NaN anywhere in it fails the test.
double column_max(const std::string& dir, const std::string& name) {
  const auto cols = floe_test::read_columns(dir + "/diagnostics.csv", {name});
  REQUIRE(cols.size() == 1);
  double m = -1e300;
  for (double v : cols[0]) {
    REQUIRE(std::isfinite(v));
    m = std::max(m, v);
  }
  return m;
}

struct Run {
  floe_test::Command cmd;
  std::string dir;
};

Run run_scene(const std::string& tag, const std::string& scene, const std::string& sets) {
  Run r;
  r.dir = floe_test::write_temp("stability_" + tag, "") + "_run";
  r.cmd = floe_test::run_floe("run " + source(scene) + " " + sets + " --set output.snapshots=false --out " + r.dir);
  return r;
}

const char* kGain = "--set 'observable+={type = \"energy_gain\", name = \"energy_gain_J\"}'";

}  // namespace

// Steel-like (200 GPa) and soft (1 MPa) floes dropped 2 cm on the plexiglass floor: both finish;
// the sub-step follows Eq. 33 (stiff: many sub-steps, soft: few) while the outer step stays the
// dry 1.25e-4 s; no energy is gained (the damped contact only removes it); the deepest overlap
// scales as Hertz's E*^(-2/5), E* the pair's modulus (plexiglass dominates the stiff pair):
// (E*_stiff / E*_soft)^(2/5) = 15.8, within 10 %; and it stays far below the 0.5 l0 failure.
TEST_CASE("Stability.stiff_and_soft_floes_land_without_gaining_energy") {
  const auto stiff = run_scene("stiff", "scenes/dem_drop_3d.toml", std::string("--set material.polypropylene.youngs_modulus=2e11 ") + kGain);
  const auto soft = run_scene("soft", "scenes/dem_drop_3d.toml", std::string("--set material.polypropylene.youngs_modulus=1e6 ") + kGain);
  REQUIRE(stiff.cmd.exit_code == 0);
  REQUIRE(soft.cmd.exit_code == 0);
  const double stiff_sub = column_max(stiff.dir, "dem_substeps"), soft_sub = column_max(soft.dir, "dem_substeps");
  const double stiff_overlap = column_max(stiff.dir, "dem_max_overlap_l0"), soft_overlap = column_max(soft.dir, "dem_max_overlap_l0");
  auto pair_modulus = [](double e_floe) { return 1.0 / ((1 - 0.37 * 0.37) / 1.0e9 + (1 - 0.40 * 0.40) / e_floe); };
  const double hertz_ratio = std::pow(pair_modulus(2e11) / pair_modulus(1e6), 0.4);
  MESSAGE(fmt::format("200 GPa: {} sub-steps, overlap {:.4f} l0; 1 MPa: {} sub-steps, overlap {:.4f} l0; ratio {:.2f} (Hertz {:.2f})",
                      stiff_sub, stiff_overlap, soft_sub, soft_overlap, soft_overlap / stiff_overlap, hertz_ratio));
  CHECK(stiff_sub > 10 * soft_sub);
  CHECK(column_max(stiff.dir, "dt") == doctest::Approx(1.25e-4));
  CHECK(observables(stiff.dir).at("energy_gain_J") <= 1e-9);
  CHECK(observables(soft.dir).at("energy_gain_J") <= 1e-9);
  CHECK(soft_overlap / stiff_overlap == doctest::Approx(hertz_ratio).epsilon(0.1));
  CHECK(soft_overlap < 0.5);
}

// xi_n = 0: no energy is gained beyond the integrator's error. With a fixed sub-step the
// symplectic integrator bounces the floe back at e = 1 within 1e-4; with Eq. 33's sub-step,
// recomputed every fluid step from the current speed, dt_s changes within the contact and the
// measured e is 1.001 (the change costs the exact energy balance): e < 1.002, and the floes'
// energy at the output times grows by less than 1e-4 of m g h. xi_n = 0.99: the floe never
// leaves the floor (its first contact does not end) and is at rest at the end. A 5 m/s impact
// finishes with a contact shallower than 0.1 l0.
TEST_CASE("Stability.undamped_overdamped_and_fast_contacts") {
  const std::string undamped_sets = "--set material.polypropylene.damping_ratio=0.0 --set material.plexiglass.damping_ratio=0.0 ";
  const auto undamped = run_scene("undamped", "scenes/dem_drop_3d.toml", undamped_sets + kGain);
  const auto fixed = run_scene("undamped_fixed", "scenes/dem_drop_3d.toml", undamped_sets + "--set system.dem/subcycle.substep=2e-7");
  const auto overdamped = run_scene("overdamped", "scenes/dem_drop_3d.toml",
                                    "--set material.polypropylene.damping_ratio=0.99 --set material.plexiglass.damping_ratio=0.99");
  const auto fast = run_scene("fast", "scenes/dem_drop_3d.toml", "--set 'floe.0.velocity=[0.0, 0.0, -5.0]'");
  REQUIRE(undamped.cmd.exit_code == 0);
  REQUIRE(fixed.cmd.exit_code == 0);
  REQUIRE(overdamped.cmd.exit_code == 0);
  REQUIRE(fast.cmd.exit_code == 0);
  const auto u = observables(undamped.dir), f = observables(fixed.dir), o = observables(overdamped.dir);
  const auto end = floe_test::read_columns(overdamped.dir + "/bodies.csv", {"vx", "vy", "vz"});
  REQUIRE(!end[2].empty());
  const double rest_speed = std::hypot(end[0].back(), end[1].back(), end[2].back());
  MESSAGE(fmt::format("xi_n = 0: e = {:.5f} (fixed sub-step {:.6f}), gain {:.3g} J; xi_n = 0.99: speed at the end {:.2g} m/s; "
                      "5 m/s: overlap {:.4f} l0",
                      u.at("rebound_ratio"), f.at("rebound_ratio"), u.at("energy_gain_J"), rest_speed,
                      column_max(fast.dir, "dem_max_overlap_l0")));
  CHECK(std::abs(f.at("rebound_ratio") - 1.0) < 1e-4);
  CHECK(u.at("rebound_ratio") < 1.002);
  CHECK(u.at("rebound_ratio") > 0.99);
  CHECK(u.at("energy_gain_J") < 1e-4 * 0.085 * 9.81 * 0.02);
  CHECK(std::isnan(o.at("rebound_ratio")));  // the first contact never ends
  CHECK(rest_speed < 1e-3);
  CHECK(column_max(fast.dir, "dem_max_overlap_l0") < 0.1);
}

// A fixed dt over the CFL limit is refused at load, naming [time] dt and the limit; at the limit
// the still tank runs and its number density stays within 2 % of n0.
TEST_CASE("Stability.fixed_dt_at_and_over_the_cfl_limit") {
  const auto over = run_scene("over", "scenes/hydrostatic_2d.toml", "--set time.dt=1e-3 --set end_time=0.1");
  CAPTURE(over.cmd.output);
  CHECK(over.cmd.exit_code == 2);
  CHECK(over.cmd.output.find("[time] dt: 0.001 s breaks the CFL condition (Eq. 32)") != std::string::npos);
  const auto at = run_scene("at", "scenes/hydrostatic_2d.toml", "--set time.dt=4.115e-4 --set end_time=0.3");
  REQUIRE(at.cmd.exit_code == 0);
  CHECK(column_max(at.dir, "mean_pnd_error") < 0.02);
}

// A 1 m column on a dry bed (front speed ~2 sqrt(g h) = 6.3 m/s, 2 cm particles): finishes,
// the adaptive dt keeps the Courant number at or below C_r = 0.2, the volume is kept within 2 %.
// The scene's velocity scale is set to 1 m/s, far below the flow's speed, so the step must
// follow max|u| (Eq. 32) and not the scale: with u_ref at Ritter's 6.26 m/s (as before) the
// Courant bound held by construction, whatever the step did with max|u|. Checked: with a time
// step that ignores max|u| (dt = C_r l0 / u_ref) this run no longer finishes.
TEST_CASE("Stability.a_one_metre_column_collapses_within_the_courant_limit") {
  const auto r = run_scene("r", "scenes/martin_moyce_n2_2d.toml",
                           "--set spacing=0.02 --set end_time=0.8 --set 'fluid_block.0.max=[0.5, 1.0]' --set 'tank.0.max=[3.0, 1.5]' "
                           "--set 'domain.min=[-0.1, -0.1]' --set 'domain.max=[3.1, 1.6]' --set time.max_velocity=1.0");
  CAPTURE(r.cmd.output);
  REQUIRE(r.cmd.exit_code == 0);
  const double courant = column_max(r.dir, "courant"), speed = column_max(r.dir, "max_speed");
  const auto o = observables(r.dir);
  MESSAGE(fmt::format("1 m column: max speed {:.2f} m/s, max Courant {:.3f}, volume error {:.4f}", speed, courant, o.at("volume_error")));
  CHECK(courant <= 0.2 + 1e-9);
  CHECK(speed > 3.0);
  CHECK(std::abs(o.at("volume_error")) < 0.02);
}

// Splash thrown out of an open tank: nine particles shot up at 3 m/s leave the top of [domain].
// By default that stops the run naming the particle; with escaped_fluid = "park" they are taken
// out of the flow (at rest below the tank, counted in fluid_parked) and the run finishes with
// the tank's water undisturbed: its bed pressure stays within 5 % of rho g h.
TEST_CASE("Stability.fluid_leaving_the_domain_stops_the_run_or_is_parked") {
  const std::string splash =
      "--set spacing=0.01 --set end_time=0.5 --set 'fluid_block+={min = [0.05, 0.2], max = [0.08, 0.23], velocity = [0.0, 3.0]}' "
      "--set 'domain.min=[-0.03, -0.1]' ";
  const auto stop = run_scene("escape_stop", "scenes/hydrostatic_2d.toml", splash);
  CAPTURE(stop.cmd.output);
  CHECK(stop.cmd.exit_code == 1);
  CHECK(stop.cmd.output.find("(fluid) left the domain or is not finite") != std::string::npos);
  const auto park = run_scene("escape_park", "scenes/hydrostatic_2d.toml", splash + "--set system.neighbour/cell_list.escaped_fluid=park");
  CAPTURE(park.cmd.output);
  REQUIRE(park.cmd.exit_code == 0);
  CHECK(column_max(park.dir, "fluid_parked") == 9);
  CHECK(observables(park.dir).at("p_bed_Pa") == doctest::Approx(1000.0 * 9.81 * 0.15).epsilon(0.05));
  // No room below the tank for the parked fluid: refused at load, saying how much to lower it.
  const auto tight =
      run_scene("escape_tight", "scenes/hydrostatic_2d.toml", "--set spacing=0.01 --set system.neighbour/cell_list.escaped_fluid=park");
  CHECK(tight.cmd.exit_code == 2);
  CHECK(tight.cmd.output.find("needs room below the lowest particle") != std::string::npos);
}
