// SPDX-License-Identifier: MIT
#include "systems/mps/free_surface.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::mps {

FreeSurfaceDetection::FreeSurfaceDetection(engine::SystemArgs& a) : fluid_(common::FluidParameters::read(a)) {
  beta_ = a.params.get_real("beta", 0.97, engine::Bounds::open_closed(0.0, 1.0), "surface threshold beta of Eq. 28");
  deviation_ = a.params.get_real("centroid_deviation", 0.2, engine::Bounds::closed(0.0, 4.0),
                                 "surface threshold rho of Eq. 28, in units of l0 (up to 4: beyond the neighbourhood, "
                                 "no particle would be a surface particle)");
  wet_walls_only_ = a.params.get_bool("wet_walls_only", true,
                                      "a wall or floe-wall particle with no fluid particle within r_e takes no pressure "
                                      "that step, as a dummy (the paper's wall layer is the one in contact with the "
                                      "fluid); false: every wall particle is a pressure unknown, a dry one at P = 0 or "
                                      "at the Laplacian's average of its neighbours");
}

void FreeSurfaceDetection::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().read<systems::NumberDensity>().write<FreeSurface>();
}

void FreeSurfaceDetection::run(engine::StepContext& ctx) {
  const auto& inter = ctx.resource<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  const auto nd = ctx.read<systems::NumberDensity>();
  auto surface = ctx.write<FreeSurface>();
  const double n0 = fluid_.kernel.n0, limit = deviation_ * fluid_.kernel.l0;
  const auto fluid_rows = ctx.range(systems::ParticleKind::Fluid);
  auto classify = [&](Index i) {
    const auto si = as_size(i);
    std::uint8_t s = 0;
    if (nd[si] < beta_ * n0) {
      Vec3 centroid = Vec3::Zero();
      for (std::size_t k = inter.begin(si); k < inter.end(si); ++k)
        centroid += inter.weight[k] * (pos[as_size(inter.index[k])] - pos[si]);
      const double sigma = nd[si] > 0.0 ? centroid.norm() / nd[si] : 1e300;
      s = sigma > limit ? 1 : 0;
    }
    surface[si] = s;
  };
  // A wall or floe-wall particle with no fluid particle within r_e is not in contact with the
  // fluid this step: it takes no pressure, as a dummy (see the class documentation).
  auto classify_solid = [&](Index i) {
    if (wet_walls_only_) {
      const auto si = as_size(i);
      bool wet = false;
      for (std::size_t k = inter.begin(si); k < inter.end(si) && !wet; ++k) wet = fluid_rows.contains(inter.index[k]);
      if (!wet) {
        surface[si] = FreeSurface::kDry;
        return;
      }
    }
    classify(i);
  };
  const auto walls = ctx.range(systems::ParticleKind::Wall);
  const auto floe_walls = ctx.range(systems::ParticleKind::FloeWall);
  common::parallel_range(fluid_rows.begin, fluid_rows.end, classify);
  common::parallel_range(walls.begin, walls.end, classify_solid);
  common::parallel_range(floe_walls.begin, floe_walls.end, classify_solid);

  const auto fluid = ctx.layout().owned_range(systems::ParticleKind::Fluid);  // ghosts: counted by their owner
  const double interior = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    return surface[as_size(i)] ? 0.0 : 1.0;
  });
  const double err = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    return surface[si] ? 0.0 : std::abs(nd[si] - n0) / n0;
  });
  ctx.report("mean_pnd_error", interior > 0 ? err / interior : 0.0, engine::OverRanks::Mean, interior);
  ctx.report("surface_fluid", static_cast<double>(fluid.size()) - interior, engine::OverRanks::Sum);
}

}  // namespace systems::mps
