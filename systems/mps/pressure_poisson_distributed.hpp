// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"
#include "systems/mps/pressure_poisson.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace systems::mps {

/// Global row of a particle's pressure unknown in the distributed PPE (-1: none): written for
/// the owned particles, refreshed to their ghosts, so a row's columns can name other ranks'
/// unknowns.
struct PressureRow : engine::Component<std::int32_t> {
  static constexpr std::string_view kName = "pressure_row";
  static constexpr std::string_view kUnits = "";
  static constexpr bool kOutput = false;
};

/// The pressure Poisson equation of mps/pressure_poisson (paper Eqs. 14-15, the same rows, the
/// same keys: [system."mps/pressure_poisson"]) on a run over several ranks (MPI build): each
/// rank assembles the rows of its owned unknowns, numbered contiguously from its offset (an
/// exclusive scan of the ranks' counts), with the columns of ghost neighbours taken from their
/// owners' numbers (PressureRow, refreshed); hypre solves it (PCG + BoomerAMG,
/// systems/common/hypre_pcg.hpp) to the same relative residual, warm-started from the previous
/// pressure. Each rank then holds its owned particles' pressure; parallel/refresh_pressure
/// brings it to their ghosts. The single-process AMG keys are accepted and unused here.
class PressurePoissonDistributed final : public engine::SystemBase<PressurePoissonDistributed> {
 public:
  static constexpr std::string_view kName = "mps/pressure_poisson_distributed";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  explicit PressurePoissonDistributed(engine::SystemArgs& args);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;
  bool runs_on_ranks() const override { return true; }

 private:
  std::unique_ptr<PressurePoisson> equation_;  // parameters of the one-process system
  std::vector<std::int64_t> cols_;
  std::vector<std::size_t> row_start_;
  std::vector<double> vals_, diag_, b_, x_;
  std::vector<Index> particle_of_;
};

}  // namespace systems::mps
