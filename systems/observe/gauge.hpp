// SPDX-License-Identifier: MIT
#pragma once
/// @file The water level at a gauge line, shared by observe/water_level and the wave observers,
/// and the frame of an observer that records one gauge over a window.
#include "engine/registry/registry.hpp"
#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/mps.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/observe/fluid_neighbours.hpp"
#include "systems/observe/wave_record.hpp"

#include <fmt/format.h>

#include <cmath>

namespace systems::observe {

/// A vertical gauge line at (x, y) (y unused in 2D), read one of two ways (`method`):
/// - "top" (the default): the top of the highest connected fluid particle (centre + l0/2)
///   within l0 of the line; a particle with fewer than `min_neighbours` fluid neighbours within
///   r_e is spray and does not count. A dry gauge reads `bed_z`. It moves in steps of a particle
///   as the surface passes through the lattice, so it resolves a crest or trough to about l0/2.
/// - "column": the depth of the water column over the bed from the fluid's volume around the
///   line, eta = bed_z + sum_i l0^d w(x_i - x) [w(y_i - y)], w(s) = max(0, 1 - |s|/b)/b a hat of
///   half-width b = 2 l0 that integrates to one; each particle holds l0^d of water. It moves
///   smoothly as particles cross the line, like a resistance gauge that measures the wetted
///   length, and averages the surface over +-2 l0 (for lambda = 100 l0 the crest reads
///   1 - (k b)^2/12 = 0.999 of itself). It assumes water from the bed up (no air pocket below
///   the surface) and the fluid's own compression (under 1 %) is read as a lower level; both
///   cancel in a wave height.
struct GaugeLine {
  enum class Method { Top, Column };
  double x = 0.0, y = 0.0, bed_z = 0.0, l0 = 0.0;
  int dim = 3;
  long min_neighbours = 3;
  Method method = Method::Top;

  /// Reads the gauge's `x_key` (and `y_key` in 3D), checked to lie in the domain, and the keys
  /// every gauge of the observable shares (bed_z, min_neighbours).
  static GaugeLine read(engine::SystemArgs& a, const std::string& x_key = "x", const std::string& y_key = "y") {
    GaugeLine g;
    g.l0 = a.scene.spacing, g.dim = a.scene.dimension;
    auto coordinate = [&](const std::string& key, int axis) {
      const double v = a.params.require_real(key, {}, fmt::format("{} of the gauge [m]", "xyz"[axis]));
      if (v < a.scene.domain_min[axis] || v > a.scene.domain_max[axis])
        a.params.fail(key, fmt::format("the gauge lies outside the domain ({} m, domain {} to {} m): it would always read bed_z",
                                       v, a.scene.domain_min[axis], a.scene.domain_max[axis]));
      return v;
    };
    g.x = coordinate(x_key, 0);
    if (g.dim == 3) g.y = coordinate(y_key, 1);
    g.bed_z = a.params.get_real("bed_z", 0.0, {}, "height of the bed [m] (reported when the gauge is dry)");
    g.min_neighbours = a.params.get_int("min_neighbours", 3, engine::Bounds::closed(0, 1000),
                                        "fewest fluid neighbours within r_e for a particle to count (not spray)");
    g.method = a.params.get_choice("method", "top", {"top", "column"},
                                   "top: the highest connected particle's top (steps of l0); column: the depth from the "
                                   "fluid's volume within 2 l0 of the line (smooth)") == "column"
                   ? Method::Column
                   : Method::Top;
    return g;
  }

  /// The level now [m], reduced over the ranks.
  double level(engine::StepContext& ctx) const {
    const auto pos = ctx.read<engine::Position>();
    const auto& inter = ctx.resource<Interactions>();
    const auto fluid = ctx.range(systems::ParticleKind::Fluid);  // neighbours: ghosts count
    const auto own = ctx.layout().owned_range(systems::ParticleKind::Fluid);
    if (method == Method::Column) {
      const double b = 2.0 * l0, volume = std::pow(l0, dim);
      const auto hat = [b](double s) { return std::max(0.0, 1.0 - std::abs(s) / b) / b; };
      const double depth = ctx.all_sum(common::parallel_sum(own.begin, own.end, [&](engine::Index i) {
        const auto si = engine::as_size(i);
        const double wx = hat(pos[si].x() - x);
        if (wx == 0.0) return 0.0;
        return volume * wx * (dim == 3 ? hat(pos[si].y() - y) : 1.0);
      }));
      return bed_z + depth;
    }
    const double z = ctx.all_max(common::parallel_max(own.begin, own.end, [&](engine::Index i) {
      const auto si = engine::as_size(i);
      if (std::abs(pos[si].x() - x) > l0 || (dim == 3 && std::abs(pos[si].y() - y) > l0)) return -1e300;
      if (fluid_neighbours(inter, si, fluid) < min_neighbours) return -1e300;
      return pos[si].z();
    }));
    return z > -1e299 ? z + 0.5 * l0 : bed_z;
  }
};

}  // namespace systems::observe

namespace systems::observe {

/// The frame of an observer that records one gauge's level over a window and reports a
/// statistic of the record (observe/wave_height, observe/wave_period): keys `name`, the gauge's
/// (GaugeLine::read) and the window's (t_start, t_end); the record is its checkpointed state.
/// Derived supplies kName and `double report(const WaveRecord&) const`.
template <class Derived>
class GaugeRecordObserver : public engine::SystemBase<Derived> {
 public:
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit GaugeRecordObserver(engine::SystemArgs& a)
      : name_(a.params.require_string("name", "")), gauge_(GaugeLine::read(a)), window_(ObservationWindow::read(a)),
        dead_band_(a.params.get_real("dead_band", 0.5 * a.scene.spacing, engine::Bounds::non_negative(),
                                     "an up-crossing counts once the level has fallen this far below the mean since "
                                     "the last one [m] (default l0 / 2: the top-particle gauge moves in steps of up to "
                                     "l0, and a step back across the mean is not a wave; a wave less than about 3 l0 "
                                     "high needs a smaller band, or 0)")),
        ranks_(a.scene.ranks) {}
  void declare(engine::AccessList& a) const override {
    a.read<engine::Position>().read<Interactions>().read<engine::Clock>().write<engine::Observables>();
    engine::declare_communication(a, ranks_);
  }
  void run(engine::StepContext& ctx) override {
    const double t = ctx.clock().time;
    const double level = gauge_.level(ctx);  // every rank takes part in the reduction
    if (window_.contains(t)) record_.add(t, level);
    ctx.resource_mut<engine::Observables>().set(name_, static_cast<const Derived&>(*this).report(record_));
  }
  /// The level is reduced over the ranks; the record is the same on every rank.
  bool runs_on_ranks() const override { return true; }
  void save(engine::StateSection& out) const override { record_.save(out, "level"); }
  void load(const engine::StateSection& in) override { record_.load(in, "level"); }

 protected:
  UpCrossing up_crossing(const WaveRecord& record) const { return zero_up_crossing(record, dead_band_); }

 private:
  std::string name_;
  GaugeLine gauge_;
  ObservationWindow window_;
  double dead_band_ = 0.0;
  WaveRecord record_;
  int ranks_ = 1;
};

}  // namespace systems::observe
