// SPDX-License-Identifier: MIT
#include "systems/couple/structure_loads.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/resources.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/rank_records.hpp"
#include "systems/common/wall_normals.hpp"
#include "systems/scene/floe.hpp"
#include "systems/scene/structure.hpp"

#include <cmath>
#include <limits>

namespace systems::couple {

StructureLoads::StructureLoads(engine::SystemArgs& a)
    : dim_(a.scene.dimension), ranks_(a.scene.ranks), lays_wall_faces_(scene::floes(a.description).empty()) {
  for (const auto& s : scene::structures(a.description)) structures_.push_back({s.label, as_size(s.body)});
  const auto& floes = scene::floes(a.description);
  for (std::size_t i = 0; i < floes.size(); ++i) {
    const auto b = as_size(floes[i].body);
    if (floe_number_.size() <= b) floe_number_.resize(b + 1, std::numeric_limits<std::size_t>::max());
    floe_number_[b] = i;
  }
}

void StructureLoads::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<engine::BodyStore>()
      .read_if_present<StructureContacts>()
      .write<StructureLoadRecord>()
      .write<engine::ObservedSeries>();
  if (lays_wall_faces_)
    a.read<engine::Position>().read<engine::BodyOffset>().read<engine::Kind>().write<WallNormal>().write<FaceFlag>().write<WallArea>();
  engine::declare_communication(a, ranks_);
}

namespace {
/// The components a structure's row holds: x, y, z of the force and moment in 3D; the
/// in-plane force (x, z) and the moment about y in 2D.
std::vector<std::string> component_names(int dim) {
  if (dim == 2) return {"fx", "fz", "my"};
  return {"fx", "fy", "fz", "mx", "my", "mz"};
}
void put_components(std::vector<double>& row, int dim, const Vec3& f, const Vec3& m) {
  if (dim == 2) {
    row.insert(row.end(), {f.x(), f.z(), m.y()});
    return;
  }
  row.insert(row.end(), {f.x(), f.y(), f.z(), m.x(), m.y(), m.z()});
}
}  // namespace

void StructureLoads::setup(engine::StepContext& ctx) {
  if (lays_wall_faces_)  // before the first step's couple/pressure_force: every setup runs before step 1
    common::compute_wall_normals(ctx.resource<engine::BodyStore>(), ctx.read<engine::Position>(), ctx.read<engine::BodyOffset>(),
                                 ctx.read<engine::Kind>(), ctx.scene().spacing, ctx.scene().dimension, ctx.write<WallNormal>(),
                                 ctx.write<FaceFlag>(), ctx.write<WallArea>());
  std::vector<std::string> columns{"step", "t"};
  for (const auto& s : structures_)
    for (const char* source : {"water", "floes", "floes_peak"})
      for (const auto& c : component_names(dim_)) columns.push_back(fmt::format("{}_{}_{}", s.label, c, source));
  auto& series = ctx.resource_mut<engine::ObservedSeries>();
  series_ = series.add("structures.csv", columns);
  contacts_series_ = series.add("structure_contacts.csv", {"step", "t", "structure", "floe", "fx", "fy", "fz", "mx", "my", "mz"});
  ctx.resource_mut<StructureLoadRecord>().structures.assign(structures_.size(), {});
}

void StructureLoads::run(engine::StepContext& ctx) {
  const auto& clock = ctx.clock();
  const auto& store = ctx.resource<engine::BodyStore>();
  const std::size_t hydro = store.channel(kHydroLoad);
  auto& record = ctx.resource_mut<StructureLoadRecord>();
  record.structures.assign(structures_.size(), {});
  for (std::size_t i = 0; i < structures_.size(); ++i) {
    const auto& load = store.bodies[structures_[i].body].loads[hydro];
    record.structures[i].water_force = load.force, record.structures[i].water_moment = load.torque;
  }
  // The floes' contacts: this step's impulses (each rank its own pairs), summed over the ranks.
  records_.clear();
  constexpr std::size_t kWidth = 7;  // key (structure, floe), impulse, angular impulse
  const double bodies = static_cast<double>(store.bodies.size());
  if (ctx.has<StructureContacts>()) {
    const auto& contacts = ctx.resource<StructureContacts>();
    if (contacts.step == clock.step)
      for (const auto& e : contacts.entries)
        records_.insert(records_.end(), {static_cast<double>(e.structure) * bodies + static_cast<double>(e.floe), e.impulse.x(),
                                         e.impulse.y(), e.impulse.z(), e.angular_impulse.x(), e.angular_impulse.y(),
                                         e.angular_impulse.z()});
  }
  const auto merged = common::merge_over_ranks(ctx, records_, kWidth, [](std::span<double> a, std::span<const double> b) {
    for (std::size_t k = 1; k < a.size(); ++k) a[k] += b[k];
  });
  // The sub-step peaks: per component the largest magnitude over the ranks' records.
  peak_records_.clear();
  if (ctx.has<StructureContacts>()) {
    const auto& contacts = ctx.resource<StructureContacts>();
    if (contacts.step == clock.step)
      for (const auto& p : contacts.peaks)
        peak_records_.insert(peak_records_.end(), {static_cast<double>(p.structure), p.force.x(), p.force.y(), p.force.z(),
                                                   p.moment.x(), p.moment.y(), p.moment.z()});
  }
  const auto peaks = common::merge_over_ranks(ctx, peak_records_, kWidth, [](std::span<double> a, std::span<const double> b) {
    for (std::size_t k = 1; k < a.size(); ++k)
      if (std::abs(b[k]) > std::abs(a[k])) a[k] = b[k];
  });
  for (std::size_t r = 0; r < peaks.size(); r += kWidth)
    for (std::size_t i = 0; i < structures_.size(); ++i)
      if (structures_[i].body == static_cast<std::size_t>(peaks[r])) {
        record.structures[i].floes_peak_force = Vec3(peaks[r + 1], peaks[r + 2], peaks[r + 3]);
        record.structures[i].floes_peak_moment = Vec3(peaks[r + 4], peaks[r + 5], peaks[r + 6]);
      }
  auto& series = ctx.resource_mut<engine::ObservedSeries>();
  const double dt = clock.dt;
  // The row is the step's, labelled as diagnostics.csv labels it: by the step number and the
  // time at its end (the engine advances the clock after the step's systems have run).
  const double step = static_cast<double>(clock.step + 1), t = clock.time + dt;
  for (std::size_t r = 0; r < merged.size(); r += kWidth) {
    const auto body = static_cast<std::size_t>(merged[r] / bodies);
    const auto floe = static_cast<std::size_t>(merged[r] - static_cast<double>(body) * bodies);
    const Vec3 f = Vec3(merged[r + 1], merged[r + 2], merged[r + 3]) / dt;
    const Vec3 m = Vec3(merged[r + 4], merged[r + 5], merged[r + 6]) / dt;
    for (std::size_t i = 0; i < structures_.size(); ++i)
      if (structures_[i].body == body) {
        record.structures[i].floes_force += f, record.structures[i].floes_moment += m;
        const double floe_number = floe < floe_number_.size() ? static_cast<double>(floe_number_[floe]) : -1.0;
        series.row(contacts_series_, {step, t, static_cast<double>(i), floe_number, f.x(),
                                      f.y(), f.z(), m.x(), m.y(), m.z()});
      }
  }
  std::vector<double> row{step, t};
  for (const auto& l : record.structures) {
    put_components(row, dim_, l.water_force, l.water_moment);
    put_components(row, dim_, l.floes_force, l.floes_moment);
    put_components(row, dim_, l.floes_peak_force, l.floes_peak_moment);
  }
  series.row(series_, std::move(row));
}

}  // namespace systems::couple
