// SPDX-License-Identifier: MIT
#pragma once
/// @file Geometric-aggregation algebraic multigrid, used as the PPE preconditioner.
///
/// Level 0 is the PPE matrix. Unknowns are grouped by the cubic cell (side 2 l0) their particle
/// lies in; each coarser level groups the cells of the level below in 2 x 2 x 2 blocks. The
/// prolongation is piecewise constant (plain aggregation), the coarse matrices are Galerkin
/// products P^T A P, the coarsest level is solved exactly (dense Cholesky). One application is a
/// symmetric V-cycle (damped Jacobi before and after, the coarse correction scaled by
/// `over_correction`, as plain aggregation needs; Vanek 1995, Notay 2010), so it is a valid
/// preconditioner for conjugate gradients. Everything is rebuilt each step (the matrix changes)
/// in arrays that keep their capacity; loops are parallel and deterministic.
///
/// The hierarchy works in single precision (matrix values, diagonals and the cycle's vectors;
/// Galerkin sums accumulate in double): the V-cycle streams the level-0 matrix twice per
/// application and is bound by memory bandwidth, so 4-byte values make it about a third
/// cheaper. A preconditioner only has to approximate A^-1: its 1e-7 rounding is far below the
/// error of one V-cycle (a factor ~0.3), while conjugate gradients keep the matrix, residual and
/// solution in double and reach the same tolerance (mixed-precision AMG preconditioning as in
/// e.g. Anzt et al. 2019; the iteration counts are in bench/README.md).
#include "engine/core/types.hpp"
#include "engine/store/uninitialised.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace systems::common {

using engine::Index;
using engine::as_size;

class AggregationAmg {
 public:
  struct Options {
    double jacobi_weight = 0.8;
    int sweeps = 1;               ///< Jacobi sweeps before and after the coarse correction
    double over_correction = 1.4; ///< scale of the coarse-grid correction
    Index coarsest = 64;          ///< solve exactly at or below this many unknowns
  };

  /// `row_start/cols/vals` hold the off-diagonal entries, `diag` the diagonal; `cell` gives each
  /// row's integer cell coordinates at level 0 (non-negative).
  void setup(std::span<const std::size_t> row_start, std::span<const Index> cols, std::span<const double> vals,
             std::span<const double> diag, std::span<const std::array<std::int32_t, 3>> cell, const Options& options);
  /// z = M^{-1} r (one V-cycle from a zero guess); returns r.z (a deterministic sum, as
  /// conjugate gradients need it next and the last pass of the cycle has both at hand).
  double apply(std::span<const double> r, std::span<double> z);
  int levels() const { return static_cast<int>(levels_.size()); }
  Index size(int level) const { return levels_[as_size(level)].n; }
  /// Off-diagonal entries of level `level`'s matrix, and of its A P product (none on the
  /// coarsest): what one V-cycle streams (bench/bench_flow.cpp's traffic model).
  std::size_t entries(int level) const { return levels_[as_size(level)].cols.size(); }
  std::size_t ap_entries(int level) const {
    return as_size(level) + 1 < levels_.size() ? levels_[as_size(level)].ap_total : 0;
  }

 private:
  struct Level {
    Index n = 0;
    // Matrix: the pattern of level 0 points at the caller's arrays, its values are a float copy.
    std::vector<std::size_t> row_start_own;
    std::vector<Index> cols_own;
    std::span<const std::size_t> row_start;
    std::span<const Index> cols;
    std::vector<float> vals, diag, inv_diag;
    // Aggregation onto the next level.
    std::vector<Index> aggregate;                 ///< row -> coarse row
    std::vector<std::size_t> member_start;        ///< coarse row -> its rows (CSR)
    std::vector<Index> members;
    std::vector<std::array<std::int32_t, 3>> cell;  ///< integer cell coordinates of each row
    // A P (rows of this level, columns of the next): the post-smoothing residual after the
    // coarse correction is r - oc (AP) x_c, one pass over AP instead of one over A.
    // Rows in chunks, each packed from its chunk's room (see galerkin()): row i is
    // [ap_offset[i], ap_offset[i] + ap_count[i]).
    std::vector<std::size_t> ap_offset;
    std::vector<Index> ap_count;
    engine::UninitialisedVector<Index> ap_cols;
    engine::UninitialisedVector<float> ap_vals;
    std::size_t ap_chunk_capacity = 0;  ///< entries of room per chunk
    std::size_t ap_total = 0;           ///< entries held
    // Work vectors of the V-cycle.
    std::vector<float> b, x, r;
  };
  void aggregate(Level& fine, Level& coarse);
  void galerkin(Level& fine, Level& coarse);
  double cycle(std::size_t level, std::span<const double> in, std::span<double> out);
  void residual(const Level& l, std::span<float> out) const;

  Options options_;
  std::vector<Level> levels_;
  std::vector<std::int64_t> key_;  // scratch of the aggregation
  std::vector<Index> order_;
  std::vector<double> sums_;  // Galerkin sums of the level being built, in double
  std::vector<Index> count_;
  Eigen::MatrixXd coarse_dense_;
  Eigen::LLT<Eigen::MatrixXd> coarse_llt_;
  bool coarse_ok_ = false;
};

}  // namespace systems::common
