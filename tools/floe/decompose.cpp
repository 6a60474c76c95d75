// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "tools/floe/decompose.hpp"

#include "engine/core/error.hpp"
#include "engine/parallel/particle_exchange.hpp"
#include "engine/store/core_components.hpp"
#include "systems/neighbour/cell_list.hpp"

#include <fmt/format.h>
#include <mpi.h>

#include <algorithm>

namespace floe_cli {

int run_decompose(engine::Simulation& sim, const DecomposeOptions& o) {
  auto& store = sim.store();
  const auto kinds = store.kind_count();
  if (!o.weights.empty() && o.weights.size() != kinds)
    throw engine::SceneError(fmt::format("decompose: --weights: {} values given; accepted: one per particle kind ({})",
                                         o.weights.size(), kinds));
  double width = o.width;
  if (!(width > 0.0)) {
    const auto* list = dynamic_cast<const systems::neighbour::CellList*>(sim.find_system("neighbour/cell_list"));
    if (!list) throw engine::SceneError("decompose: the scene has no neighbour/cell_list; give --width");
    width = list->halo_width();
  }
  const auto& bounds = sim.scene().info;
  const double lo = bounds.domain_min[o.axis], hi = bounds.domain_max[o.axis];
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);

  engine::parallel::SlabDecomposition slabs(ranks, o.axis, lo, hi);
  engine::parallel::ParticleExchange exchange(MPI_COMM_WORLD);
  exchange.keep_own_slab(store, slabs);
  slabs.balance(MPI_COMM_WORLD, store, o.weights);
  exchange.migrate(store, slabs);
  exchange.build_halo(store, slabs, width);

  // One row per rank: owned and ghosts by kind, halo neighbours, the balanced weight.
  const int per_rank = static_cast<int>(2 * kinds + 2);
  std::vector<double> mine(static_cast<std::size_t>(per_rank), 0), all(static_cast<std::size_t>(per_rank * ranks), 0);
  for (std::size_t k = 0; k < kinds; ++k) {
    mine[k] = store.owned_range(k).size();
    mine[kinds + k] = store.ghost_range(k).size();
    mine[2 * kinds + 1] += (o.weights.empty() ? 1.0 : o.weights[k]) * store.owned_range(k).size();
  }
  mine[2 * kinds] = exchange.stats().halo_neighbours;
  MPI_Gather(mine.data(), per_rank, MPI_DOUBLE, all.data(), per_rank, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (rank != 0) return 0;
  engine::print_stdout("slabs along {} over [{:.4g}, {:.4g}] m, halo width {:.4g} m, {} ranks; a particle is {} bytes with all its columns\n",
             "xyz"[o.axis], lo, hi, width, ranks, exchange.stats().record_bytes);
  std::string head = "rank  from [m]   to [m]";
  for (std::size_t k = 0; k < kinds; ++k) head += fmt::format(" {:>11}", store.kind_name(k));
  head += "      owned     ghosts  ghosts/owned  neighbours";
  engine::print_stdout("{}\n", head);
  double total_owned = 0, total_ghosts = 0, total_weight = 0, max_weight = 0;
  for (int r = 0; r < ranks; ++r) {
    const auto* row = all.data() + r * per_rank;
    double owned = 0, ghosts = 0;
    std::string line = fmt::format("{:>4} {:>9.4f} {:>8.4f}", r, r == 0 ? lo : slabs.cut(r), r == ranks - 1 ? hi : slabs.cut(r + 1));
    for (std::size_t k = 0; k < kinds; ++k) {
      line += fmt::format(" {:>11}", row[k]);
      owned += row[k];
      ghosts += row[kinds + k];
    }
    line += fmt::format(" {:>10} {:>10} {:>13.3f} {:>11}", owned, ghosts, owned > 0 ? ghosts / owned : 0.0, row[2 * kinds]);
    engine::print_stdout("{}\n", line);
    total_owned += owned;
    total_ghosts += ghosts;
    total_weight += row[2 * kinds + 1];
    max_weight = std::max(max_weight, row[2 * kinds + 1]);
  }
  engine::print_stdout("total {} particles, {} ghosts ({:.3f} a particle); weight imbalance max/mean {:.3f}; a refresh of position "
             "and velocity sends {:.3g} MB in all\n",
             total_owned, total_ghosts, total_ghosts / total_owned, max_weight / (total_weight / ranks),
             total_ghosts * 48.0 / 1e6);
  return 0;
}

}  // namespace floe_cli
