// SPDX-License-Identifier: MIT
#include "systems/observe/volume_error.hpp"

#include "systems/mps/parallel.hpp"

namespace systems::observe {

VolumeError::VolumeError(engine::SystemArgs& a) : kernel_(mps::FluidParameters::read(a).kernel) {
  name_ = a.params.require_string("name", "");
}

void VolumeError::declare(engine::AccessList& a) const {
  a.read<NumberDensity>().read<FreeSurface>().write<engine::Observables>();
}

void VolumeError::run(engine::StepContext& ctx) {
  const auto nd = ctx.read<NumberDensity>();
  const auto surface = ctx.read<FreeSurface>();
  const auto fluid = ctx.range(engine::ParticleKind::Fluid);
  const double n0 = kernel_.n0;
  auto bulk = [&](std::size_t i) { return !surface[i] && nd[i] >= 0.5 * n0; };
  const double count = mps::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    return bulk(static_cast<std::size_t>(i)) ? 1.0 : 0.0;
  });
  const double sum = mps::parallel_sum(fluid.begin, fluid.end, [&](Index i) {
    const auto si = static_cast<std::size_t>(i);
    return bulk(si) ? n0 / nd[si] - 1.0 : 0.0;
  });
  ctx.resource_mut<engine::Observables>().set(name_, count > 0 ? sum / count : 0.0);
}

}  // namespace systems::observe
