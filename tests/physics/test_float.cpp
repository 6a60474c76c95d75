// SPDX-License-Identifier: MIT
// A block released in still water (scenes/float_rest_2d.toml, l0 = 2.5 mm): it settles at
// its Archimedes draft d = (rho_s / rho_f) h (../shared/validation/analytic_floating_block_
// draft.csv) within one particle spacing, and the pressure force on it (Eq. 30) carries its
// weight within 2 %. Averages over [0.5, 1.5] s: the 2D tank barely damps the heave (about
// +-1.5 mm, period ~0.27 s), so one sample is not the equilibrium; several periods are.
#include "engine/store/body_store.hpp"
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

TEST_CASE("Float.block_in_still_water_settles_at_its_draft_and_the_pressure_force_carries_its_weight") {
  auto sim = floe_test::load_scene("float_rest_2d.toml");
  const auto& body = sim->resources().get<engine::BodyStore>().bodies.back();
  const double l0 = sim->scene().info.spacing;
  // The block's height and mass on the lattice (8 particles of 2.5 mm, 868 kg/m^3).
  const double height = 8 * l0, weight = body.mass * 9.81;
  auto& clock = sim->resources().get<engine::Clock>();
  double draft = 0, force = 0;
  int n = 0;
  double next = 0.01;
  while (clock.time < clock.end_time - 1e-12) {
    sim->step();
    if (clock.time >= next - 1e-12) {
      next += 0.01;
      sim->observe();
      if (clock.time < 0.5) continue;
      for (const auto& [name, v] : sim->resources().get<engine::Observables>().values)
        if (name == "draft_m") draft += v;
      force += body.force_hydro.z();
      ++n;
    }
  }
  REQUIRE(n > 90);
  draft /= n, force /= n;
  const double archimedes = 868.0 / 1000.0 * height;
  MESSAGE(fmt::format("mean draft {:.3f} mm (Archimedes {:.3f} mm, {:+.2f} l0); mean F_h {:.4f} N/m vs weight {:.4f} N/m ({:+.2f} %)",
                      1e3 * draft, 1e3 * archimedes, (draft - archimedes) / l0, force, weight, 100 * (force / weight - 1)));
  CHECK(std::abs(draft - archimedes) < l0);
  CHECK(std::abs(force / weight - 1) < 0.02);
}
