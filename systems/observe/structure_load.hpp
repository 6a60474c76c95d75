// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

#include <string>

namespace systems::observe {

/// The peak or the impulse of one component of a structure's load over a window [t_start,
/// t_end] (couple/structure_loads, every step): `structure` (label; default the first),
/// `component` (fx, fy, fz: the force [N]; mx, my, mz: the moment about the structure's centre
/// [N m]; magnitude: |F|), `source` (water: the pressure; floes: the contacts; all: both), and
/// `quantity`: peak, the value of largest magnitude over the window's steps (with its sign), or
/// impulse, sum of value x dt over the steps ending in the window [N s, N m s]. The floes' part
/// of a peak is taken at the sub-step resolution (their force at the DEM sub-step where it was
/// largest: a contact shorter than the fluid step peaks inside it), of an impulse as the mean
/// over each step (impulse / dt); `magnitude` takes |F| of the per-component peaks. 2D: per
/// metre of depth. It samples every step, not only at the output times, so a contact spike shorter
/// than an output interval is not missed.
class StructureLoad final : public engine::SystemBase<StructureLoad> {
 public:
  static constexpr std::string_view kName = "observe/structure_load";
  static constexpr engine::Phase kPhase = engine::Phase::Couple;  // every step, after couple/structure_loads
  explicit StructureLoad(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  bool runs_on_ranks() const override { return true; }
  void save(engine::StateSection& out) const override { out.put("peak", peak_), out.put("impulse", impulse_); }
  void load(const engine::StateSection& in) override { peak_ = in.get<double>("peak"), impulse_ = in.get<double>("impulse"); }

 private:
  std::string name_;
  std::size_t structure_ = 0;
  int component_ = 0;  ///< 0-2 force x y z, 3-5 moment x y z, 6 |F|
  bool water_ = true, floes_ = true, impulse_quantity_ = false;
  double t_start_ = 0.0, t_end_ = 0.0;
  double peak_ = 0.0, impulse_ = 0.0;
};

}  // namespace systems::observe
