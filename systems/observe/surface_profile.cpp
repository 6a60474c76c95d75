// SPDX-License-Identifier: MIT
#include "engine/core/print.hpp"
#include "systems/observe/surface_profile.hpp"

#include "engine/scene/scene.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/mps.hpp"
#include "systems/observe/fluid_neighbours.hpp"
#include "systems/scene/tank.hpp"
#include "systems/components/particle_kind.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace systems::observe {

SurfaceProfile::SurfaceProfile(engine::SystemArgs& a) : l0_(a.scene.spacing), ranks_(a.scene.ranks) {
  times_ = a.params.get_real_list("times", {0.41, 0.83, 1.50}, engine::Bounds::non_negative(),
                                  "times of the profiles [s] (paper Fig. 7: 0.41, 0.83, 1.50)");
  if (times_.empty()) a.params.fail("times", "give at least one time");
  if (!std::is_sorted(times_.begin(), times_.end())) a.params.fail("times", "list the times in increasing order");
  // Times after the end are not reached: said once at load (not refused: a run shortened with
  // --set end_time for a quick look is the usual case).
  std::vector<double> late;
  for (double t : times_)
    if (t > a.description.end_time + 1e-12) late.push_back(t);
  if (!late.empty())
    engine::print_stderr("floe: note: {}: [{}] times: {} s after end_time = {} s: {} profile(s) will not be written\n",
               a.params.scene().file(), a.params.path(), fmt::join(late, ", "), a.description.end_time, late.size());
  const auto& tanks = scene::tanks(a.description);
  const double x0 = tanks.empty() ? 0.0 : tanks.front().min.x(), x1 = tanks.empty() ? 0.0 : tanks.front().max.x();
  if (tanks.empty() && !(a.params.has("x_min") && a.params.has("x_max")))
    a.params.fail("x_min", "give x_min and x_max: the scene has no tank");
  x_min_ = a.params.get_real("x_min", x0, {}, "start of the profile [m] (default: the first tank's upstream end)");
  x_max_ = a.params.get_real("x_max", x1, {}, "end of the profile [m] (default: the first tank's downstream end)");
  if (!(x_max_ > x_min_ + l0_)) a.params.fail("x_max", "must lie more than one spacing beyond x_min");
  bed_z_ = a.params.get_real("bed_z", tanks.empty() ? 0.0 : tanks.front().min.z(), {}, "height of the bed [m]");
  max_gap_ = a.params.get_real("max_gap", 4.0, engine::Bounds::positive(),
                               "a vertical gap wider than this, in l0, ends the water column (splash above it)") * l0_;
  min_neighbours_ = a.params.get_int("min_neighbours", 4, engine::Bounds::closed(0, 1000),
                                     "fewest fluid neighbours within r_e for a particle to count (not spray)");
}

void SurfaceProfile::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().read<engine::Clock>().write<engine::ObservedTables>();
  engine::declare_communication(a, ranks_);
}

void SurfaceProfile::run(engine::StepContext& ctx) {
  const double t = ctx.clock().time;  // observers run after the step, the clock already advanced
  if (next_ >= times_.size() || t < times_[next_] - 1e-9) return;
  const auto pos = ctx.read<engine::Position>();
  const auto& inter = ctx.resource<Interactions>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const auto columns = static_cast<std::size_t>(std::ceil((x_max_ - x_min_) / l0_ - 1e-9));
  // Per column: heights of connected fluid (+1 as the flag) and of floe particles (0), which fill
  // the column like water so a floe riding on the water does not cut it.
  std::vector<std::vector<std::pair<double, int>>> heights(columns);
  auto column = [&](double x) {
    const double c = std::floor((x - x_min_) / l0_);
    return c < 0.0 || c >= static_cast<double>(columns) ? columns : static_cast<std::size_t>(c);
  };
  // The particles this process owns (all on one process; on several ranks every rank's, gathered).
  std::vector<double> points;  // column, height, fluid flag
  const auto owned_fluid = ctx.layout().owned_range(systems::ParticleKind::Fluid);
  for (Index i = owned_fluid.begin; i < owned_fluid.end; ++i) {
    const auto si = as_size(i);
    const std::size_t c = column(pos[si].x());
    if (c == columns || fluid_neighbours(inter, si, fluid) < min_neighbours_) continue;
    points.insert(points.end(), {static_cast<double>(c), pos[si].z(), 1.0});
  }
  for (auto kind : {systems::ParticleKind::FloeWall, systems::ParticleKind::FloeInner}) {
    const auto r = ctx.layout().owned_range(kind);
    for (Index i = r.begin; i < r.end; ++i) {
      const auto si = as_size(i);
      if (const std::size_t c = column(pos[si].x()); c != columns) points.insert(points.end(), {static_cast<double>(c), pos[si].z(), 0.0});
    }
  }
  if (ctx.ranks() > 1) points = ctx.all_gather(points);
  for (std::size_t k = 0; k + 3 <= points.size(); k += 3)
    heights[static_cast<std::size_t>(points[k])].emplace_back(points[k + 1], static_cast<int>(points[k + 2]));
  engine::ObservedTables::Table table{fmt::format("profile_{:.2f}.csv", times_[next_]), {"x", "z"}, {}};
  for (std::size_t c = 0; c < columns; ++c) {
    auto& h = heights[c];
    std::sort(h.begin(), h.end());
    double top = bed_z_;
    // The column starts at the bed: its lowest particle must be within one gap of it.
    if (!h.empty() && h.front().first - bed_z_ <= max_gap_) {
      for (std::size_t k = 0; k < h.size(); ++k) {
        if (k > 0 && h[k].first - h[k - 1].first > max_gap_) break;
        if (h[k].second) top = h[k].first + 0.5 * l0_;
      }
    }
    table.rows.push_back({x_min_ + (static_cast<double>(c) + 0.5) * l0_, top});
  }
  ctx.resource_mut<engine::ObservedTables>().pending.push_back(std::move(table));
  while (next_ < times_.size() && t >= times_[next_] - 1e-9) ++next_;
}

}  // namespace systems::observe
