// SPDX-License-Identifier: MIT
#include "systems/mps/pressure_poisson_distributed.hpp"

#include "engine/parallel/decomposition.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/hypre_pcg.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

namespace systems::mps {

using systems::ParticleKind;

PressurePoissonDistributed::PressurePoissonDistributed(engine::SystemArgs& a) {
  // The keys of mps/pressure_poisson, read from its table: a scene is the same scene on any
  // number of ranks.
  auto params = a.root.table("system", "parameters of each system").table("mps/pressure_poisson", "parameters of this system");
  engine::SystemArgs args{params, a.root, a.scene, a.description, a.registry};
  equation_ = std::make_unique<PressurePoisson>(args);
}

std::string PressurePoissonDistributed::describe() const {
  return fmt::format("hypre PCG + BoomerAMG over the ranks, tolerance {:.1e}, alpha_c = {:.1e}, gamma = {}",
                     equation_->tolerance_, equation_->compressibility_, equation_->relaxation_);
}

void PressurePoissonDistributed::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<Interactions>()
      .read<NumberDensity>()
      .read<FreeSurface>()
      .write<Pressure>()
      .write<PressureRow>()
      .write<engine::parallel::Decomposition>()
      .write<engine::Communication>();
}

void PressurePoissonDistributed::run(engine::StepContext& ctx) {
  const auto& eq = *equation_;
  const auto& inter = ctx.resource<Interactions>();
  const auto nd = ctx.read<NumberDensity>();
  const auto surface = ctx.read<FreeSurface>();
  const auto& layout = ctx.layout();
  const auto rows = ctx.range(ParticleKind::Fluid, ParticleKind::Wall);
  const auto floe = ctx.range(ParticleKind::FloeWall);
  // A dry wall (FreeSurface::kDry) is not in contact with the fluid: no pressure, as a dummy.
  auto has_pressure = [&](Index j) {
    return (rows.contains(j) || floe.contains(j)) && surface[as_size(j)] != FreeSurface::kDry;
  };
  auto& d = ctx.resource_mut<engine::parallel::Decomposition>();

  // This rank's unknowns: its owned pressure particles off the free surface, in store order
  // (the kinds' ranges follow each other in kind order).
  particle_of_.clear();
  for (auto kind : {ParticleKind::Fluid, ParticleKind::Wall, ParticleKind::FloeWall}) {
    const auto own = layout.owned_range(kind);
    for (Index i = own.begin; i < own.end; ++i)
      if (!surface[as_size(i)]) particle_of_.push_back(i);
  }
  const auto m = static_cast<std::int64_t>(particle_of_.size());
  std::int64_t first = 0, total = 0;
  ctx.communicate([&] {
    MPI_Exscan(&m, &first, 1, MPI_INT64_T, MPI_SUM, d.comm);
    if (ctx.rank() == 0) first = 0;  // MPI_Exscan leaves rank 0's result undefined
    MPI_Allreduce(&m, &total, 1, MPI_INT64_T, MPI_SUM, d.comm);
  });
  if (total > std::int64_t{2147483647})
    ctx.fail("the PPE has {} unknowns over the ranks; hypre is built with 32-bit global indices (at most 2^31 - 1)", total);
  auto row = ctx.write<PressureRow>();
  std::fill(row.begin(), row.end(), -1);
  for (std::int64_t u = 0; u < m; ++u) row[as_size(particle_of_[as_size(u)])] = static_cast<std::int32_t>(first + u);
  const std::array<std::string, 1> row_column{std::string(PressureRow::kName)};
  auto& store = ctx.exchange_store(row_column);
  ctx.communicate([&] { d.exchange->refresh(store, row_column); });

  // The rows of -(Eq. 14), mps/pressure_poisson's, with global columns.
  const auto k = eq.row_constants(ctx.clock().dt);
  row_start_.assign(1, 0);
  cols_.clear(), vals_.clear(), diag_.clear(), b_.clear(), x_.clear();
  const auto pressure = ctx.read<Pressure>();
  for (const Index i : particle_of_) {
    const auto si = as_size(i);
    diag_.push_back(PressurePoisson::row(inter, si, k, has_pressure, [&](Index j, double value) {
      if (row[as_size(j)] >= 0) cols_.push_back(row[as_size(j)]), vals_.push_back(value);
    }));
    row_start_.push_back(cols_.size());
    b_.push_back(PressurePoisson::rhs(k, nd[si]));
    x_.push_back(pressure[si]);
  }
  double bb = 0.0;
  for (const double v : b_) bb += v * v;
  bb = ctx.all_sum(bb);
  systems::common::DistributedSolve result;
  if (bb > 0.0) {
    // hypre's own messages are inside its solve, with its arithmetic: timed as ppe_solve_s, not
    // as communication wait (which would then be the whole solve).
    const auto t0 = std::chrono::steady_clock::now();
    result = common::hypre_pcg_solve(d.comm, first, total, row_start_, cols_, vals_, diag_, b_, x_, eq.tolerance_,
                             static_cast<int>(eq.max_iterations_));
    ctx.report("ppe_solve_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
               engine::OverRanks::Max);  // the slowest rank sets the step
    if (!std::isfinite(result.relative_residual))
      ctx.fail("PPE solution is not finite ({} unknowns over {} ranks)", total, ctx.ranks());
    if (result.relative_residual > eq.tolerance_)
      ctx.fail("PPE did not converge: relative residual {:.3e} after {} iterations (tolerance {:.1e}, {} unknowns over {} "
               "ranks); raise [system.\"mps/pressure_poisson\"] max_iterations or check the scene",
               result.relative_residual, result.iterations, eq.tolerance_, total, ctx.ranks());
  } else {
    std::fill(x_.begin(), x_.end(), 0.0);
  }
  auto p = ctx.write<Pressure>();
  std::fill(p.begin(), p.end(), 0.0);
  for (std::size_t u = 0; u < particle_of_.size(); ++u)
    p[as_size(particle_of_[u])] = eq.clamp_negative_ ? std::max(x_[u], 0.0) : x_[u];
  ctx.report("ppe_iterations", result.iterations, engine::OverRanks::Same);  // one solve over all ranks
  ctx.report("ppe_residual", result.relative_residual, engine::OverRanks::Same);
  ctx.report("ppe_unknowns", static_cast<double>(total), engine::OverRanks::Same);
}

}  // namespace systems::mps
