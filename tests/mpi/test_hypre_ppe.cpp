// SPDX-License-Identifier: MIT
// The distributed PPE solver (hypre PCG + BoomerAMG over MPI ranks) against the single-process
// AMG-PCG of mps/pressure_poisson, on the same matrix: the PPE the 3D hydrostatic tank assembles
// after a few steps. Run by ctest as `mpiexec -n 1 | 2 | 4 test_mpi`: every rank builds the same
// scene (so the same matrix), holds one contiguous block of its rows, and the two solutions must
// agree to the accuracy both solves were asked for.
#include "engine/run/simulation.hpp"
#include "systems/common/hypre_pcg.hpp"
#include "systems/mps/pressure_poisson.hpp"
#include "systems/register_builtin.hpp"
#include "tests/mpi/ranks.hpp"

#include <doctest/doctest.h>
#include <mpi.h>

#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

TEST_CASE("HyprePpe.distributed_solve_of_the_hydrostatic_tank_matches_the_single_process_amg_pcg") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  // l0 = 1 cm: ~1,500 fluid particles, ~1,000 unknowns with the walls; the serial solve is
  // pushed to 1e-12 so that its error is far below the tolerance the comparison allows.
  auto sim = std::make_unique<engine::Simulation>(
      std::string(FLOE_SOURCE_DIR) + "/scenes/hydrostatic_3d.toml",
      std::vector<std::string>{"spacing=0.01", "system.mps/pressure_poisson.tolerance=1e-12"}, registry);
  for (int i = 0; i < 5; ++i) sim->step();
  const auto* ppe = dynamic_cast<const systems::mps::PressurePoisson*>(sim->find_system("mps/pressure_poisson"));
  REQUIRE(ppe != nullptr);
  const auto sys = ppe->assembled_system();
  const auto m = static_cast<std::int64_t>(sys.diag.size());
  REQUIRE(m > 500);

  // This rank's block of rows, in CSR with global columns.
  const int ranks = floe_test::rank_count(), rank = floe_test::this_rank();
  const std::int64_t first = m * rank / ranks, last = m * (rank + 1) / ranks;
  std::vector<std::size_t> row_start{0};
  std::vector<std::int64_t> cols;
  std::vector<double> vals, diag, b, x;
  for (std::int64_t r = first; r < last; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    for (std::size_t q = sys.row_start[ur]; q < sys.row_start[ur + 1]; ++q) cols.push_back(sys.cols[q]), vals.push_back(sys.vals[q]);
    row_start.push_back(cols.size());
    diag.push_back(sys.diag[ur]), b.push_back(sys.rhs[ur]), x.push_back(0.0);
  }
  constexpr double kTolerance = 1e-10;
  const auto result = systems::common::hypre_pcg_solve(MPI_COMM_WORLD, first, m, row_start, cols, vals, diag, b, x,
                                                    kTolerance, 500);
  CHECK(result.relative_residual <= kTolerance);
  CHECK(result.iterations > 0);
  CHECK(result.iterations < 60);  // an AMG-preconditioned solve, not a plain CG (~hundreds here)

  // The whole solution on every rank.
  std::vector<int> counts(static_cast<std::size_t>(ranks)), displs(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r)
    counts[static_cast<std::size_t>(r)] = static_cast<int>(m * (r + 1) / ranks - m * r / ranks),
    displs[static_cast<std::size_t>(r)] = static_cast<int>(m * r / ranks);
  std::vector<double> all(static_cast<std::size_t>(m));
  MPI_Allgatherv(x.data(), static_cast<int>(x.size()), MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE,
                 MPI_COMM_WORLD);

  // Its residual with the single-process matrix, and its distance to the single-process solution.
  // Both are within 1e-10 (hypre) and 1e-12 (serial) of b in the residual, and the relative
  // error is at most the condition number times the relative residual: with kappa below 1e4 for
  // this PPE (its compressibility term bounds the smallest eigenvalue), they agree to 1e-6 (about
  // 1e-11 measured). A wrong row, column or block would be off by O(1).
  double r2 = 0.0, b2 = 0.0, d2 = 0.0, x2 = 0.0;
  for (std::size_t u = 0; u < all.size(); ++u) {
    double ax = sys.diag[u] * all[u];
    for (std::size_t q = sys.row_start[u]; q < sys.row_start[u + 1]; ++q) ax += sys.vals[q] * all[static_cast<std::size_t>(sys.cols[q])];
    r2 += (sys.rhs[u] - ax) * (sys.rhs[u] - ax), b2 += sys.rhs[u] * sys.rhs[u];
    d2 += (all[u] - sys.solution[u]) * (all[u] - sys.solution[u]), x2 += sys.solution[u] * sys.solution[u];
  }
  CHECK(std::sqrt(r2 / b2) <= 2.0 * kTolerance);
  CHECK(std::sqrt(d2 / x2) < 1e-6);
  if (rank == 0)
    MESSAGE("ranks ", ranks, ": ", m, " unknowns, hypre ", result.iterations, " iterations, residual ",
          result.relative_residual, ", |x_hypre - x_serial| / |x_serial| = ", std::sqrt(d2 / x2));
}
