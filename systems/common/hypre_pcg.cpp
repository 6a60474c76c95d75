// SPDX-License-Identifier: MIT
#include "systems/common/hypre_pcg.hpp"

#include <HYPRE.h>
#include <HYPRE_parcsr_ls.h>

#include <fmt/format.h>

#include <stdexcept>
#include <vector>

namespace systems::common {

namespace {
void check(HYPRE_Int code, const char* what) {
  // hypre keeps a sticky error flag; a convergence failure (HYPRE_ERROR_CONV) is reported by the
  // caller from the residual, every other error is a bug of the call.
  if (code != 0 && !HYPRE_CheckError(code, HYPRE_ERROR_CONV)) {
    char message[256] = {};
    HYPRE_DescribeError(code, message);
    HYPRE_ClearAllErrors();
    throw std::runtime_error(fmt::format("hypre: {} failed: {}", what, message));
  }
  HYPRE_ClearAllErrors();
}

/// The hypre objects of one solve, destroyed however the solve ends.
struct HypreObjects {
  HYPRE_IJMatrix a = nullptr;
  HYPRE_IJVector b = nullptr, x = nullptr;
  HYPRE_Solver pcg = nullptr, amg = nullptr;
  HypreObjects() = default;
  HypreObjects(const HypreObjects&) = delete;
  HypreObjects& operator=(const HypreObjects&) = delete;
  ~HypreObjects() {
    if (amg) HYPRE_BoomerAMGDestroy(amg);
    if (pcg) HYPRE_ParCSRPCGDestroy(pcg);
    if (x) HYPRE_IJVectorDestroy(x);
    if (b) HYPRE_IJVectorDestroy(b);
    if (a) HYPRE_IJMatrixDestroy(a);
  }
};

/// An IJ vector over this rank's rows, filled from `values`.
void make_vector(MPI_Comm comm, HYPRE_BigInt lo, HYPRE_BigInt hi, std::span<const double> values,
                 const std::vector<HYPRE_BigInt>& rows, HYPRE_IJVector& v) {
  check(HYPRE_IJVectorCreate(comm, lo, hi, &v), "IJVectorCreate");
  check(HYPRE_IJVectorSetObjectType(v, HYPRE_PARCSR), "IJVectorSetObjectType");
  check(HYPRE_IJVectorInitialize(v), "IJVectorInitialize");
  check(HYPRE_IJVectorSetValues(v, static_cast<HYPRE_Int>(rows.size()), rows.data(), values.data()), "IJVectorSetValues");
  check(HYPRE_IJVectorAssemble(v), "IJVectorAssemble");
}
}  // namespace

DistributedSolve hypre_pcg_solve(MPI_Comm comm, std::int64_t first_row, std::int64_t global_rows,
                                 std::span<const std::size_t> row_start, std::span<const std::int64_t> cols,
                                 std::span<const double> vals, std::span<const double> diag, std::span<const double> b,
                                 std::span<double> x, double tolerance, int max_iterations) {
  static_assert(sizeof(HYPRE_Real) == sizeof(double), "hypre must be built in double precision");
  const std::size_t n = diag.size();
  if (row_start.size() != n + 1 || b.size() != n || x.size() != n)
    throw std::logic_error("hypre_pcg_solve: row_start, b and x must match the local rows");
  if (first_row < 0 || first_row + static_cast<std::int64_t>(n) > global_rows)
    throw std::logic_error("hypre_pcg_solve: the local rows lie outside the global ones");
  const HYPRE_BigInt lo = first_row, hi = first_row + static_cast<HYPRE_BigInt>(n) - 1;

  // The matrix, row by row: the diagonal first (hypre's ParCSR keeps it first anyway).
  HypreObjects h;
  HYPRE_IJMatrix& a = h.a;
  check(HYPRE_IJMatrixCreate(comm, lo, hi, lo, hi, &a), "IJMatrixCreate");
  check(HYPRE_IJMatrixSetObjectType(a, HYPRE_PARCSR), "IJMatrixSetObjectType");
  std::vector<HYPRE_Int> sizes(n);
  for (std::size_t r = 0; r < n; ++r) sizes[r] = static_cast<HYPRE_Int>(row_start[r + 1] - row_start[r] + 1);
  check(HYPRE_IJMatrixSetRowSizes(a, sizes.data()), "IJMatrixSetRowSizes");
  check(HYPRE_IJMatrixInitialize(a), "IJMatrixInitialize");
  std::vector<HYPRE_BigInt> rows(n), row_cols;
  std::vector<double> row_vals;
  for (std::size_t r = 0; r < n; ++r) {
    rows[r] = lo + static_cast<HYPRE_BigInt>(r);
    row_cols.assign(1, rows[r]);
    row_vals.assign(1, diag[r]);
    for (std::size_t q = row_start[r]; q < row_start[r + 1]; ++q) {
      if (cols[q] < 0 || cols[q] >= global_rows) throw std::logic_error("hypre_pcg_solve: a column outside the matrix");
      row_cols.push_back(static_cast<HYPRE_BigInt>(cols[q]));
      row_vals.push_back(vals[q]);
    }
    HYPRE_Int count = static_cast<HYPRE_Int>(row_cols.size());
    check(HYPRE_IJMatrixSetValues(a, 1, &count, &rows[r], row_cols.data(), row_vals.data()), "IJMatrixSetValues");
  }
  check(HYPRE_IJMatrixAssemble(a), "IJMatrixAssemble");
  HYPRE_ParCSRMatrix par_a = nullptr;
  check(HYPRE_IJMatrixGetObject(a, reinterpret_cast<void**>(&par_a)), "IJMatrixGetObject");

  make_vector(comm, lo, hi, b, rows, h.b);
  make_vector(comm, lo, hi, std::span<const double>(x.data(), x.size()), rows, h.x);
  HYPRE_IJVector vb = h.b, vx = h.x;
  HYPRE_ParVector par_b = nullptr, par_x = nullptr;
  check(HYPRE_IJVectorGetObject(vb, reinterpret_cast<void**>(&par_b)), "IJVectorGetObject");
  check(HYPRE_IJVectorGetObject(vx, reinterpret_cast<void**>(&par_x)), "IJVectorGetObject");

  HYPRE_Solver& pcg = h.pcg;
  HYPRE_Solver& amg = h.amg;
  check(HYPRE_ParCSRPCGCreate(comm, &pcg), "ParCSRPCGCreate");
  check(HYPRE_PCGSetTol(pcg, tolerance), "PCGSetTol");
  check(HYPRE_PCGSetMaxIter(pcg, max_iterations), "PCGSetMaxIter");
  check(HYPRE_PCGSetTwoNorm(pcg, 1), "PCGSetTwoNorm");  // ||r||_2 / ||b||_2, as the serial solver
  check(HYPRE_BoomerAMGCreate(&amg), "BoomerAMGCreate");
  check(HYPRE_BoomerAMGSetMaxIter(amg, 1), "BoomerAMGSetMaxIter");  // one V-cycle per application
  check(HYPRE_BoomerAMGSetTol(amg, 0.0), "BoomerAMGSetTol");
  check(HYPRE_BoomerAMGSetCoarsenType(amg, 10), "BoomerAMGSetCoarsenType");  // HMIS
  check(HYPRE_BoomerAMGSetInterpType(amg, 6), "BoomerAMGSetInterpType");     // extended+i
  check(HYPRE_BoomerAMGSetRelaxType(amg, 6), "BoomerAMGSetRelaxType");       // symmetric hybrid GS
  // 0.5, not hypre's 0.25 (a 2D default): the PPE's rows are 3D stencils of ~60 neighbours,
  // where 0.25 keeps too many strong connections and the coarse levels grow dense; the first
  // level coarsened aggressively and interpolation kept to 4 entries a row, as hypre's manual
  // recommends for 3D problems. Measured on no_blocks_dry_3d at 5 mm, 2 ranks (docs/scaling.md):
  // the whole step 41.3 -> 23.9 s for 243 steps, 5.0 -> 7.5 iterations; two aggressive levels
  // gain 5 % more at 9.5 iterations (left out).
  check(HYPRE_BoomerAMGSetStrongThreshold(amg, 0.5), "BoomerAMGSetStrongThreshold");
  check(HYPRE_BoomerAMGSetAggNumLevels(amg, 1), "BoomerAMGSetAggNumLevels");
  check(HYPRE_BoomerAMGSetPMaxElmts(amg, 4), "BoomerAMGSetPMaxElmts");
  check(HYPRE_PCGSetPrecond(pcg, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                            reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), amg),
        "PCGSetPrecond");
  check(HYPRE_ParCSRPCGSetup(pcg, par_a, par_b, par_x), "ParCSRPCGSetup");
  check(HYPRE_ParCSRPCGSolve(pcg, par_a, par_b, par_x), "ParCSRPCGSolve");
  DistributedSolve out;
  HYPRE_Int iterations = 0;
  HYPRE_Real residual = 0.0;
  check(HYPRE_PCGGetNumIterations(pcg, &iterations), "PCGGetNumIterations");
  check(HYPRE_PCGGetFinalRelativeResidualNorm(pcg, &residual), "PCGGetFinalRelativeResidualNorm");
  out.iterations = static_cast<int>(iterations), out.relative_residual = residual;
  check(HYPRE_IJVectorGetValues(vx, static_cast<HYPRE_Int>(n), rows.data(), x.data()), "IJVectorGetValues");
  return out;
}

}  // namespace systems::common
