// SPDX-License-Identifier: MIT
#include "systems/mps/number_density.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"

namespace systems::mps {

std::string NumberDensity::describe() const {
  return fmt::format("r_e = {:.4g} m, n0 = {:.6g}, lambda = {:.6g} m^2", fluid_.kernel.re, fluid_.kernel.n0,
                     fluid_.kernel.lambda);
}

void NumberDensity::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<NeighbourList>().write<systems::NumberDensity>().write<Interactions>();
}

void NumberDensity::run(engine::StepContext& ctx) {
  const auto& nl = ctx.resource<NeighbourList>();
  auto& inter = ctx.resource_mut<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  auto nd = ctx.write<systems::NumberDensity>();
  const std::size_t n = pos.size();
  inter.offsets.assign(nl.offsets.begin(), nl.offsets.end());
  inter.count.resize(n);
  inter.index.resize(nl.index.size());
  inter.weight.resize(nl.index.size());
  const double re2 = fluid_.kernel.re * fluid_.kernel.re;
  parallel_range(0, static_cast<Index>(n), [&](Index i) {
    const auto si = as_size(i);
    std::size_t out = inter.offsets[si];
    double sum = 0.0;
    // Branch-free: the list holds the skin too, and once the flow has disordered the lattice
    // whether an entry lies within r_e follows no pattern a branch predictor can learn (about
    // 40 % do not). Every entry is weighed and written; the cursor advances only for those
    // inside, and the others add w * 0 = 0 to the sum (no sum changes: the same digits).
    for (std::size_t k = nl.offsets[si]; k < nl.offsets[si + 1]; ++k) {
      const Index j = nl.index[k];
      const double r2 = (pos[as_size(j)] - pos[si]).squaredNorm();
      const bool inside = r2 < re2;
      const double w = fluid_.kernel.weight_inside(std::sqrt(r2)) * static_cast<double>(inside);
      inter.index[out] = j;
      inter.weight[out] = w;
      out += as_size(inside);
      sum += w;
    }
    inter.count[si] = static_cast<Index>(out - inter.offsets[si]);
    nd[si] = sum;
  });
}

}  // namespace systems::mps
