// SPDX-License-Identifier: MIT
#include "systems/mps/number_density.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"

#include <algorithm>
#include <atomic>

namespace systems::mps {

std::string NumberDensitySum::describe() const {
  return fmt::format("r_e = {:.4g} m, n0 = {:.6g}, lambda = {:.6g} m^2", fluid_.kernel.re, fluid_.kernel.n0,
                     fluid_.kernel.lambda);
}

void NumberDensitySum::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<NeighbourList>().write<NumberDensity>().write<Interactions>();
}

void NumberDensitySum::run(engine::StepContext& ctx) {
  const auto& nl = ctx.resource<NeighbourList>();
  auto& inter = ctx.resource_mut<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  auto nd = ctx.write<NumberDensity>();
  const std::size_t n = pos.size();
  // Each chunk of rows packs its pairs from the start of the chunk's room (the list's layout:
  // a row has at most its list row's entries), so only the pairs inside r_e take memory.
  inter.offsets.resize(n), inter.count.resize(n);
  inter.chunk_capacity = nl.chunk_capacity;
  reallocate_uninitialised(inter.index, nl.reserved());
  reallocate_uninitialised(inter.weight, nl.reserved());
  const double re2 = fluid_.kernel.re * fluid_.kernel.re;
  constexpr std::size_t kRows = NeighbourList::kRowsPerChunk;
  std::atomic<std::size_t> entries{0};
  oneapi::tbb::parallel_for(std::size_t{0}, nl.chunks(), [&](std::size_t c) {
    std::size_t out = inter.chunk_base(c);
    for (std::size_t si = c * kRows; si < std::min(n, (c + 1) * kRows); ++si) {
      inter.offsets[si] = out;
      // Two phases. The list holds the skin too, and once the flow has disordered the lattice
      // whether an entry lies within r_e follows no pattern a branch predictor can learn (about
      // 40 % do not): the entries are packed first, branch-free (each is written, the cursor
      // advances only for those inside, r^2 kept in the weight's slot), then only the packed
      // ones are weighed (a root and a division each: ~40 % fewer). The same terms summed in
      // the same order as before (when every entry was weighed, the far ones masked to
      // w * 0 = 0): the same digits.
      const Vec3 pi = pos[si];
      for (std::size_t k = nl.begin(si); k < nl.end(si); ++k) {
        const Index j = nl.index[k];
        const double r2 = (pos[as_size(j)] - pi).squaredNorm();
        inter.index[out] = j;
        inter.weight[out] = r2;
        out += as_size(r2 < re2);
      }
      double sum = 0.0;
      for (std::size_t q = inter.offsets[si]; q < out; ++q) {
        const double w = fluid_.kernel.weight_inside(std::sqrt(inter.weight[q]));
        inter.weight[q] = w;
        sum += w;
      }
      inter.count[si] = static_cast<Index>(out - inter.offsets[si]);
      nd[si] = sum;
    }
    entries.fetch_add(out - inter.chunk_base(c), std::memory_order_relaxed);
  });
  inter.entries = entries.load();
}

}  // namespace systems::mps
