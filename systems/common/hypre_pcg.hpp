// SPDX-License-Identifier: MIT
#pragma once
/// @file The pressure Poisson system solved across MPI ranks by hypre: PCG preconditioned by
/// BoomerAMG (built with -DFLOE_MPI=ON only).
///
/// The rows are split over the ranks of `comm` in contiguous blocks: this rank holds the rows
/// [first_row, first_row + local rows) of the `global_rows`, as the PPE stores them (CSR of the
/// off-diagonal entries with global column numbers, the diagonal apart). The stopping rule is the
/// single-process solver's: ||b - A x||_2 <= tolerance ||b||_2 (mps/pressure_poisson). hypre's
/// PCG (Hestenes-Stiefel, Falgout & Yang, "hypre: a library of high performance
/// preconditioners", ICCS 2002), BoomerAMG with HMIS coarsening and extended+i interpolation,
/// one symmetric hybrid Gauss-Seidel sweep down and up, strength threshold 0.5, one level of
/// aggressive coarsening and at most 4 interpolation entries a row (hypre's advice for 3D).
#include <mpi.h>

#include <cstdint>
#include <span>

namespace systems::common {

struct DistributedSolve {
  int iterations = 0;
  double relative_residual = 0.0;  ///< hypre's final ||r|| / ||b||
};

/// x: the initial guess on entry (a warm start), the solution on exit (this rank's rows).
DistributedSolve hypre_pcg_solve(MPI_Comm comm, std::int64_t first_row, std::int64_t global_rows,
                                 std::span<const std::size_t> row_start, std::span<const std::int64_t> cols,
                                 std::span<const double> vals, std::span<const double> diag, std::span<const double> b,
                                 std::span<double> x, double tolerance, int max_iterations);

}  // namespace systems::common
