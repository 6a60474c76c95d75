// SPDX-License-Identifier: MIT
#pragma once
/// @file Halo refreshes of a run on several ranks (MPI build): after an operator wrote a column
/// that a later operator reads at neighbours, each rank sends its owned particles' new values to
/// their ghost copies on the ranks that hold them (ParticleExchange::refresh, point to point).
///
/// Every operator of the MPS step computes all the particles a rank holds, ghosts too (the
/// ghosts near the halo's outer edge lack neighbours, so their values are wrong); the refresh
/// then overwrites each ghost with its owner's exact value. That costs the halo's share of extra
/// arithmetic (6-20 % on 2-8 slabs, docs/scaling.md) and keeps every operator the single-process
/// code. One system per point of the step, so the graph orders it between the writer and the
/// readers by the columns it declares:
///  - refresh_predicted  (position, velocity)  after mps/prediction and motion/prescribed
///  - refresh_collided   (position, velocity)  after mps/collision
///  - refresh_density    (number_density)      after mps/number_density
///  - refresh_surface    (free_surface)        after mps/free_surface
///  - refresh_pressure   (pressure)            after the PPE
///  - refresh_corrected  (position, velocity)  after mps/correction
#include "engine/parallel/decomposition.hpp"
#include "engine/store/core_components.hpp"
#include "engine/registry/registry.hpp"
#include "systems/components/mps.hpp"

#include <array>
#include <string>

namespace systems::parallel {

template <class Derived, class... Columns>
class HaloRefresh : public engine::SystemBase<Derived> {
 public:
  explicit HaloRefresh(engine::SystemArgs&) {}
  void declare(engine::AccessList& a) const override {
    (a.write<Columns>(), ...);
    a.write<engine::parallel::Decomposition>().write<engine::Communication>();
  }
  void run(engine::StepContext& ctx) override {
    const std::array<std::string, sizeof...(Columns)> names{std::string(Columns::kName)...};
    auto& store = ctx.exchange_store(names);
    auto& d = ctx.resource_mut<engine::parallel::Decomposition>();
    ctx.communicate([&] { d.exchange->refresh(store, names); });
  }
  bool runs_on_ranks() const override { return true; }
};

struct RefreshPredicted final : HaloRefresh<RefreshPredicted, engine::Position, engine::Velocity> {
  static constexpr std::string_view kName = "parallel/refresh_predicted";
  static constexpr engine::Phase kPhase = engine::Phase::Predict;
  using HaloRefresh::HaloRefresh;
};
struct RefreshCollided final : HaloRefresh<RefreshCollided, engine::Position, engine::Velocity> {
  static constexpr std::string_view kName = "parallel/refresh_collided";
  static constexpr engine::Phase kPhase = engine::Phase::Collide;
  using HaloRefresh::HaloRefresh;
};
struct RefreshDensity final : HaloRefresh<RefreshDensity, NumberDensity> {
  static constexpr std::string_view kName = "parallel/refresh_density";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  using HaloRefresh::HaloRefresh;
};
struct RefreshSurface final : HaloRefresh<RefreshSurface, FreeSurface> {
  static constexpr std::string_view kName = "parallel/refresh_surface";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  using HaloRefresh::HaloRefresh;
};
struct RefreshPressure final : HaloRefresh<RefreshPressure, Pressure> {
  static constexpr std::string_view kName = "parallel/refresh_pressure";
  static constexpr engine::Phase kPhase = engine::Phase::Pressure;
  using HaloRefresh::HaloRefresh;
};
struct RefreshCorrected final : HaloRefresh<RefreshCorrected, engine::Position, engine::Velocity> {
  static constexpr std::string_view kName = "parallel/refresh_corrected";
  static constexpr engine::Phase kPhase = engine::Phase::Correct;
  using HaloRefresh::HaloRefresh;
};

}  // namespace systems::parallel
