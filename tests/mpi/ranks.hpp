// SPDX-License-Identifier: MIT
#pragma once
#include <mpi.h>

namespace floe_test {

inline int rank_count() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}
inline int this_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

}  // namespace floe_test
