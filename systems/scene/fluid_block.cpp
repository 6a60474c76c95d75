// SPDX-License-Identifier: MIT
#include "systems/scene/fluid_block.hpp"

#include "systems/scene/lattice.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::scene {

void FluidBlocks::read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) {
  const int dim = d.info.dimension;
  for (auto& t : root.tables("fluid_block", "boxes of fluid particles")) {
    FluidBlock b;
    b.min = t.require_vector("min", dim, "lower corner [m]");
    b.max = t.require_vector("max", dim, "upper corner [m]");
    b.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "initial velocity [m/s] (default 0)");
    if (b.velocity.norm() > kFastestStart)
      t.fail("velocity", fmt::format("|u| = {:.4g} m/s; accepted: at most {} m/s (an initial velocity of the fluid)",
                                     b.velocity.norm(), kFastestStart));
    check_box(t, b.min, b.max, dim);
    for (const auto& o : blocks)
      if (boxes_overlap(b.min, b.max, o.min, o.max, dim)) t.fail("min", "this fluid block overlaps an earlier one");
    blocks.push_back(b);
  }
}

double FluidBlocks::particle_count(const engine::SceneInfo& scene) const {
  double count = 0.0;
  for (const auto& f : blocks) count += box_cells(f.min, f.max, scene.spacing, scene.dimension);
  return count;
}

void FluidBlocks::build(engine::SceneLayout& layout) {
  const auto& d = layout.description;
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  auto tables = layout.root.tables("fluid_block", "");
  for (std::size_t fi = 0; fi < blocks.size(); ++fi) {
    const FluidBlock& f = blocks[fi];
    const auto n = lattice_counts(tables[fi], "max", f.max - f.min, l0, dim);
    for (const auto& k : layout.interiors) {
      // The tank with its wall layers: a block in them (beside, under the bed) would lay fluid
      // on wall particles, and the run would stop at step 1 without naming why.
      const Vec3 pad = Vec3::Constant(k.wall_thickness);
      Vec3 outer_max = k.max + pad;
      if (k.open_top) outer_max.z() = k.max.z();
      if (!boxes_overlap(f.min, f.max, k.min - pad, outer_max, dim)) continue;
      constexpr double eps = 1e-9;
      bool inside = f.min.x() >= k.min.x() - eps && f.max.x() <= k.max.x() + eps && f.min.z() >= k.min.z() - eps &&
                    (k.open_top || f.max.z() <= k.max.z() + eps);
      if (dim == 3) inside = inside && f.min.y() >= k.min.y() - eps && f.max.y() <= k.max.y() + eps;
      if (!inside)
        tables[fi].fail("max", fmt::format("the fluid block reaches into the walls of tank '{}' (interior "
                                           "[{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] m)",
                                           k.label, k.min.x(), k.max.x(), k.min.y(), k.max.y(), k.min.z(), k.max.z()));
    }
    for (long i = 0; i < n[0]; ++i)
      for (long j = 0; j < n[1]; ++j)
        for (long m = 0; m < n[2]; ++m) {
          const Vec3 r = lattice_point(f.min, i, j, m, l0, dim);
          bool excluded = false;
          for (const auto& o : layout.obstacles) excluded = excluded || o.covers(r);
          if (!excluded) layout.fluid.push_back({r, f.velocity, ParticleKind::Fluid, -1});
        }
  }
}

const std::vector<FluidBlock>& fluid_blocks(const engine::SceneDescription& d) {
  static const std::vector<FluidBlock> none;
  const auto* p = d.find<FluidBlocks>();
  return p ? p->blocks : none;
}

}  // namespace systems::scene
