// SPDX-License-Identifier: MIT
// The MPI tests' main: MPI around doctest, and a failure on any rank fails every rank's exit.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>
#include <mpi.h>
#include <oneapi/tbb/global_control.h>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  // One thread a rank: the ranks share the machine's cores.
  oneapi::tbb::global_control threads(oneapi::tbb::global_control::max_allowed_parallelism, 1);
  doctest::Context context(argc, argv);
  const int failed = context.run();
  int any = failed != 0, total = 0;
  MPI_Allreduce(&any, &total, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return total;
}
