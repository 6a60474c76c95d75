// SPDX-License-Identifier: MIT
// Convergence order bands of the cheap studies in scenes/studies/ (docs/accuracy.md): the error
// must fall with l0 at the order the method's known error predicts, not merely be small once.
#include "tests/support/scene_runner.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

namespace {
/// Mean of an observable over the output times t >= t_from of a scene run to its end.
double mean_observable(const std::string& scene, const std::vector<std::string>& sets, const std::string& name, double t_from) {
  auto sim = floe_test::load_scene(scene, sets);
  const auto series = floe_test::run_and_observe(*sim, 0.005);
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < series.t.size(); ++k)
    if (series.t[k] >= t_from) sum += series.values.at(name)[k], ++n;
  REQUIRE(n > 10);
  return sum / n;
}
}  // namespace

// Still water 0.15 m deep (scenes/hydrostatic_2d.toml, as scenes/studies/hydrostatic_2d.toml):
// the bed pressure averaged over [0.5, 1] s against rho g h. The free surface's Dirichlet
// condition sits half a spacing below the water line, an error of about l0 / (2h): first order.
// Measured (docs/accuracy.md): 4.9 % at 10 mm, 2.2 % at 5 mm, 0.45 % at 2.5 mm (orders 1.15,
// 2.28). The test runs the two coarse rungs and asserts an order between 0.7 and 2.5 and the
// 5 mm error below l0 / h = 3.3 % (twice the surface offset's estimate).
TEST_CASE("Convergence.hydrostatic_bed_pressure_falls_at_first_order_in_l0") {
  const double rho_g_h = 1000.0 * 9.81 * 0.15;
  const std::vector<std::string> common{"output.snapshots=false"};
  auto sets = [&](double l0) {
    auto s = common;
    s.push_back(fmt::format("spacing={}", l0));
    return s;
  };
  const double e10 = std::abs(mean_observable("hydrostatic_2d.toml", sets(0.01), "p_bed_Pa", 0.5) / rho_g_h - 1);
  const double e5 = std::abs(mean_observable("hydrostatic_2d.toml", sets(0.005), "p_bed_Pa", 0.5) / rho_g_h - 1);
  const double order = std::log(e10 / e5) / std::log(2.0);
  MESSAGE(fmt::format("bed pressure error: {:.4f} at 10 mm, {:.4f} at 5 mm: order {:.2f}", e10, e5, order));
  CHECK(order > 0.7);
  CHECK(order < 2.5);
  CHECK(e5 < 0.005 / 0.15);
}
