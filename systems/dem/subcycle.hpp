// SPDX-License-Identifier: MIT
#pragma once
#include "engine/graph/step_graph.hpp"
#include "engine/registry/registry.hpp"

#include <memory>
#include <vector>

namespace systems::dem {

/// The rigid-body sub-cycle (paper §4.4, Eq. 33, Fig. 6): one system of the outer graph that
/// runs a persistent inner graph (by default dem/contact_force -> dem/rigid_integrate) N_dt
/// times per fluid step, with dt_s = dt_f / N_dt.
///   * Candidate contacts exist (dem/contact_search): N_dt = ceil(dt_f / dt_lim), dt_lim the
///     Eq. 33 bound min t_c / 100 of the candidates, or the `substep` given by hand.
///   * None: N_dt = 1 and the contact system has nothing to do.
///   * A body leaves its search skin inside the cycle: the candidates are rebuilt and N_dt is
///     planned again over the rest of the step, so Eq. 33 holds for the new candidates too.
///   * A contact runs faster than the plan took it (a corner pivoting on a wall speeds up while
///     it touches): dem/contact_force takes Eq. 33 over the pairs in contact at each sub-step,
///     and N_dt is planned again under that bound for the sub-steps after it.
///   Reported per step: `dem_eq33_ratio`, the largest dt_s / bound, <= 1, and `dem_replans`,
///   how often N_dt was raised inside the step.
/// The hydrodynamic force and torque in the body records (and gravity) stay fixed over the
/// sub-steps; the contact force is recomputed at every one. More than `max_substeps` sub-steps
/// in one step is a numerical failure naming the step. A `substep` that breaks Eq. (33) for a
/// flat impact at `impact_speed` is refused when the scene is loaded.
class SubCycle final : public engine::SystemBase<SubCycle> {
 public:
  static constexpr std::string_view kName = "dem/subcycle";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit SubCycle(engine::SystemArgs& args);
  ~SubCycle() override;
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;
  std::string describe() const override;
  /// When its inner systems do (the default ones do): N_dt comes from the Eq. 33 bound and the
  /// stale test, both the same on every rank.
  bool runs_on_ranks() const override {
    for (const auto& s : inner_)
      if (!s->runs_on_ranks()) return false;
    return true;
  }
  /// The inner systems' own state, each under its name.
  void save(engine::StateSection& out) const override {
    for (const auto& s : inner_) {
      auto section = out.sub(s->name());
      s->save(section);
    }
  }
  void load(const engine::StateSection& in) override {
    for (const auto& s : inner_) s->load(in.sub(s->name()));
  }

 private:
  /// Sub-steps of at most `limit` over `span` seconds; more than max_substeps is a failure.
  long substeps_for(engine::StepContext& ctx, double span, double limit) const;
  std::vector<engine::ConfigTable> inner_params_;
  std::vector<std::unique_ptr<engine::System>> inner_;
  std::vector<std::unique_ptr<engine::StepContext>> inner_contexts_;
  std::unique_ptr<engine::StepGraph> graph_;
  double substep_ = 0.0;
  long max_substeps_{};
  bool chain_ = false;
  int ranks_ = 1;
};

}  // namespace systems::dem
