// SPDX-License-Identifier: MIT
#include "systems/dem/subcycle.hpp"

#include "engine/scene/scene.hpp"
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/dem/contact_search.hpp"
#include "systems/common/material.hpp"
#include "systems/scene/floe.hpp"

#include <fmt/format.h>

#include <cmath>

namespace systems::dem {

SubCycle::SubCycle(engine::SystemArgs& args) : ranks_(args.scene.ranks) {
  const auto names = args.params.get_string_list("systems", {"dem/contact_force", "dem/rigid_integrate"},
                                                 "systems of the inner graph, run every sub-step");
  auto tables = args.root.table("system", "");
  inner_params_.reserve(names.size());
  for (const auto& n : names) {
    if (n == kName) args.params.fail("systems", "dem/subcycle cannot run itself");
    inner_params_.push_back(tables.table(n, "parameters of this system"));
    engine::SystemArgs a{inner_params_.back(), args.root, args.scene, args.description, args.registry};
    inner_.push_back(args.registry.create(n, a, args.params.scene().file() + ": [system.\"dem/subcycle\"] systems"));
  }
  max_substeps_ = args.params.get_int("max_substeps", 100000, engine::Bounds::closed(1, 1e9),
                                      "most sub-steps in one fluid step before the run stops");
  const auto given = args.params.optional_real("substep", engine::Bounds::positive(),
                                               "fixed sub-step dt_s [s] (default: from Eq. 33 at every step)");
  if (!given) return;
  substep_ = *given;
  // Eq. 33 for the stiffest contact the scene can have: a floe landing flat (its largest face,
  // N pairs) on each solid it could touch, at `impact_speed`.
  const auto& d = args.description;
  const double l0 = args.scene.spacing;
  const double height = args.scene.domain_max.z() - args.scene.domain_min.z();
  double fastest = 0.0;
  for (const auto& f : scene::floes(d)) fastest = std::max(fastest, f.velocity.norm());
  const double v = args.params.get_real("impact_speed", fastest + std::sqrt(2.0 * args.scene.gravity.norm() * height),
                                        engine::Bounds::positive(),
                                        "impact speed the by-hand substep is checked at [m/s] (default: the fastest "
                                        "initial speed + free fall over the domain height)");
  const common::Materials materials = common::Materials::read(args);
  const int dim = args.scene.dimension;
  double limit = 1e300;
  std::string worst;
  auto mass_of = [&](const scene::Floe& f) { return f.mass_at(l0, dim); };  // as the body record has it
  for (const auto& f : scene::floes(d)) {
    if (f.fixed) continue;  // a held floe does not move: it is the solid others land on
    const double face = f.shape->largest_face_particles(l0, dim);  // its stiffest contact: a whole face
    const double mass = mass_of(f);
    for (std::size_t b = 0; b < materials.body_count(); ++b) {
      if (b == engine::as_size(f.body)) continue;
      const scene::Floe* o = scene::floe_of_body(d, static_cast<engine::Index>(b));
      const bool other_free = o && !o->fixed;
      const double other = other_free ? mass_of(*o) : 0.0;
      const double reduced = other_free ? mass * other / (mass + other) : mass;
      const double e = materials.pair(engine::as_size(f.body), b, other_free).modulus;
      const double t_c = common::hertz_contact_time(reduced * common::pair_depth(dim, l0) / face, 0.5 * l0, e, v);
      if (t_c / 100.0 < limit) limit = t_c / 100.0, worst = f.label;
    }
  }
  if (substep_ > limit)
    args.params.fail("substep", fmt::format("{:.4g} s breaks Eq. 33: a flat impact of floe '{}' at {:.3g} m/s lasts t_c = {:.4g} s, "
                                            "and a contact needs at least 100 sub-steps (dt_s <= {:.4g} s); lower substep or "
                                            "leave it out to take dt_s from Eq. 33 at every step",
                                            substep_, worst, v, 100.0 * limit, limit));
}

SubCycle::~SubCycle() = default;

std::string SubCycle::describe() const {
  std::string s = "inner graph:";
  for (const auto& i : inner_) s += fmt::format(" {}", i->name());
  return s + (substep_ > 0 ? fmt::format(", fixed dt_s = {:.4g} s", substep_) : ", dt_s from Eq. 33");
}

void SubCycle::declare(engine::AccessList& a) const {
  for (const auto& s : inner_) s->declare(a);
  // The sub-cycle itself searches again when a body has left its skin (ContactSearch::build).
  a.read<engine::Clock>()
      .read<engine::Position>()
      .read<engine::Velocity>()
      .read<engine::Kind>()
      .read<engine::BodyId>()
      .read<engine::ParticleId>()
      .read<WallNormal>()
      .read<FaceFlag>()
      .write<engine::BodyStore>()
      .write<ContactSearchState>()
      .write<ContactCandidates>()
      .write<DemSubStep>();
  engine::declare_communication(a, ranks_);  // it searches again (ContactSearch::build reduces over ranks)
}

void SubCycle::setup(engine::StepContext& ctx) {
  ctx.resource_mut<DemSubStep>() = DemSubStep{};
  std::vector<engine::StepGraph::Node> nodes;
  for (const auto& s : inner_) {
    engine::AccessList access;
    s->declare(access);
    inner_contexts_.push_back(ctx.nested(*s, access));
    const int slot = ctx.profiler() ? ctx.profiler()->add_system(fmt::format("{} > {}", kName, s->name())) : -1;
    nodes.push_back({s.get(), inner_contexts_.back().get(), slot});
  }
  graph_ = std::make_unique<engine::StepGraph>(std::move(nodes), ctx.profiler());
  // A chain (each system needs the one before) has nothing to run side by side: its systems
  // run in order on this thread, which saves the flow graph's wake-up (about 20 us measured
  // per trigger on the 2-core machine, as much as a 300-pair contact sub-step).
  chain_ = graph_->critical_path_length() == static_cast<int>(graph_->nodes().size());
  for (std::size_t i = 0; i < inner_.size(); ++i) inner_[i]->setup(*inner_contexts_[i]);
}

long SubCycle::substeps_for(engine::StepContext& ctx, double span, double limit) const {
  const double needed = std::ceil(span / limit - 1e-9);
  if (needed > static_cast<double>(max_substeps_))
    ctx.fail("Eq. 33 asks for {:.0f} sub-steps of {:.3g} s in this step of {:.3g} s, more than max_substeps = {} "
             "(a very stiff or very light contact); raise max_substeps or lower the outer dt",
             needed, limit, ctx.clock().dt, max_substeps_);
  return std::max(1L, static_cast<long>(needed));
}

void SubCycle::run(engine::StepContext& ctx) {
  const auto& clock = ctx.clock();
  auto& cand = ctx.resource_mut<ContactCandidates>();
  auto& state = ctx.resource_mut<ContactSearchState>();
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  auto limit = [&] { return substep_ > 0 ? substep_ : std::min(cand.substep_limit, cand.live_limit); };
  // Sub-steps left, their length, and where they start: N_dt is planned over what is left of
  // the step, and planned again whenever Eq. 33's bound falls below the sub-step: when the
  // candidates are rebuilt inside the cycle (a body left its skin: the new candidates can hold
  // a faster or lighter contact), or when a contact runs faster than the plan took it (a corner
  // pivoting on a wall speeds up while it touches: dem/contact_force bounds the pairs in contact
  // at every sub-step, and the next sub-step keeps to it).
  long count = cand.contact_possible() ? substeps_for(ctx, clock.dt, limit()) : 1;
  double dt_s = clock.dt / static_cast<double>(count), start = clock.time, worst_ratio = 0.0;
  long done = 0, total = 0, replans = 0;
  auto& sub = ctx.resource_mut<DemSubStep>();
  while (done < count) {
    if (done > 0 && cand.contact_possible()) {
      const double left = static_cast<double>(count - done) * dt_s;
      if (candidates_stale(bodies, state, cand)) ContactSearch::build(ctx, state, cand, left);
      if (cand.contact_possible() && dt_s > limit() * (1.0 + 1e-9)) {
        start += static_cast<double>(done) * dt_s;
        count = substeps_for(ctx, left, limit()), done = 0;
        dt_s = left / static_cast<double>(count);
        ++replans;
      }
    }
    if (cand.contact_possible()) worst_ratio = std::max(worst_ratio, dt_s / limit());
    sub = DemSubStep{dt_s, start + static_cast<double>(done) * dt_s, done, count, total};
    if (chain_) graph_->run_serial();
    else graph_->run();
    ++done, ++total;
  }
  sub = DemSubStep{};
  // The sub-cycle is the same on every rank (its candidates and plan are agreed).
  ctx.report("dem_substeps", static_cast<double>(total), engine::OverRanks::Same);
  ctx.report("dem_substep_s", dt_s, engine::OverRanks::Same);
  // Largest dt_s / (Eq. 33 bound of the candidates at that sub-step); at most 1 when Eq. 33 holds.
  ctx.report("dem_eq33_ratio", worst_ratio, engine::OverRanks::Same);
  ctx.report("dem_replans", static_cast<double>(replans), engine::OverRanks::Same);
}

}  // namespace systems::dem
