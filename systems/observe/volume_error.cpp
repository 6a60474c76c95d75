// SPDX-License-Identifier: MIT
#include "systems/observe/volume_error.hpp"

#include <array>

#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>

namespace systems::observe {

VolumeError::VolumeError(engine::SystemArgs& a) : kernel_(common::FluidParameters::read(a).kernel), ranks_(a.scene.ranks) {
  name_ = a.params.require_string("name", "");
}

void VolumeError::declare(engine::AccessList& a) const {
  a.read<NumberDensity>().read<FreeSurface>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void VolumeError::run(engine::StepContext& ctx) {
  const auto nd = ctx.read<NumberDensity>();
  const auto surface = ctx.read<FreeSurface>();
  const auto fluid = ctx.layout().owned_range(systems::ParticleKind::Fluid);
  const double n0 = kernel_.n0;
  auto bulk = [&](std::size_t i) { return !surface[i] && nd[i] >= 0.5 * n0; };
  const double count = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    return bulk(as_size(i)) ? 1.0 : 0.0;
  });
  const double sum = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    return bulk(si) ? n0 / nd[si] - 1.0 : 0.0;
  });
  // Compression and expansion cancel in the mean; the mean of |n_i / n0 - 1| cannot.
  const double spread = common::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    return bulk(si) ? std::abs(nd[si] / n0 - 1.0) : 0.0;
  });
  std::array<double, 3> all{count, sum, spread};
  ctx.all_sum(all);
  const double n = all[0];
  auto& obs = ctx.resource_mut<engine::Observables>();
  obs.set(name_, n > 0 ? all[1] / n : 0.0);
  obs.set(name_ + "_abs", n > 0 ? all[2] / n : 0.0);
}

}  // namespace systems::observe
