// SPDX-License-Identifier: MIT
#include "systems/mps/pressure_gradient.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <Eigen/LU>

#include <cmath>

namespace systems::mps {
constexpr double kDetTol = 1e-3;  // det(C) relative to (tr C / 3)^3 below which C counts as singular

CorrectedPressureGradient::CorrectedPressureGradient(engine::SystemArgs& a) : fluid_(common::FluidParameters::read(a)) {
  stabilise_ = a.params.get_bool("minimum_pressure", true, "use P^_i = min over the neighbourhood (Eq. 18)");
  conservative_ = read_conservative(a.params);
  if (conservative_ && a.params.has("minimum_pressure"))
    a.params.fail("minimum_pressure", "applies to form = \"corrected\" only (the conservative form has no P^_i)");
  volume_ = std::pow(a.scene.spacing, a.scene.dimension);
}

bool CorrectedPressureGradient::read_conservative(engine::ConfigTable& params) {
  return params.get_choice("form", "corrected", {"corrected", "conservative"},
                           "corrected: Eq. 18 (paper); conservative: momentum-conserving pair form, "
                           "floes take the pairs' reaction") == "conservative";
}

void CorrectedPressureGradient::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Pressure>().read<Interactions>().write<PressureGradient>();
}

Vec3 CorrectedPressureGradient::gradient(std::size_t i, std::span<const Vec3> pos, std::span<const double> p,
                                  const Interactions& inter, engine::IndexRange pressure_rows,
                                  engine::IndexRange floe_rows, int dim, double n0, double l0, bool stabilise) {
  auto has_pressure = [&](Index j) { return pressure_rows.contains(j) || floe_rows.contains(j); };
  double pmin = p[i];
  if (stabilise)
    for (std::size_t k = inter.begin(i); k < inter.end(i); ++k) {
      const Index j = inter.index[k];
      if (has_pressure(j)) pmin = std::min(pmin, p[as_size(j)]);
    }
  engine::Mat3 c = engine::Mat3::Zero();
  Vec3 g = Vec3::Zero();
  for (std::size_t k = inter.begin(i); k < inter.end(i); ++k) {
    const Index j = inter.index[k];
    if (!has_pressure(j)) continue;
    const auto sj = as_size(j);
    const Vec3 rij = pos[sj] - pos[i];
    const double r2 = clamped_r2(rij, l0);
    const double w = inter.weight[k];
    c.noalias() += (w / r2) * rij * rij.transpose();
    g += ((p[sj] - pmin) * w / r2) * rij;
  }
  if (dim == 2) c(1, 1) = 1.0;  // y is not a direction in 2D
  const double scale = c.trace() / 3.0;
  const double det = c.determinant();
  if (scale > 0.0 && det > kDetTol * scale * scale * scale) return c.inverse() * g;
  return (dim / n0) * g;  // degenerate support: the standard (uncorrected) MPS gradient
}

void CorrectedPressureGradient::run(engine::StepContext& ctx) {
  const auto& inter = ctx.resource<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  const auto p = ctx.read<Pressure>();
  auto grad = ctx.write<PressureGradient>();
  const auto fluid = ctx.range(systems::ParticleKind::Fluid);
  const auto rows = ctx.range(systems::ParticleKind::Fluid, systems::ParticleKind::Wall);
  const auto floe = ctx.range(systems::ParticleKind::FloeWall);
  const int dim = ctx.scene().dimension;
  const double n0 = fluid_.kernel.n0, l0 = fluid_.kernel.l0;
  if (!conservative_) {
    common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
      grad[as_size(i)] = gradient(as_size(i), pos, p, inter, rows, floe, dim, n0, l0, stabilise_);
    });
    return;
  }
  const auto floe_all = ctx.range(systems::ParticleKind::FloeWall, systems::ParticleKind::FloeInner);
  floe_share_.resize(as_size(fluid.size()));
  const double to_force = -volume_ * dim / n0;  // force on i = -V <grad P>_i
  common::parallel_range(fluid.begin, fluid.end, [&](Index i) {
    const auto si = as_size(i);
    Vec3 g = Vec3::Zero(), from_floes = Vec3::Zero();
    for (std::size_t k = inter.begin(si); k < inter.end(si); ++k) {
      const Index j = inter.index[k];
      const auto sj = as_size(j);
      const bool has_p = rows.contains(j) || floe.contains(j);
      const Vec3 t = conservative_pair(p[si], p[sj], has_p, pos[sj] - pos[si], inter.weight[k], l0);
      g += t;
      if (floe_all.contains(j)) from_floes += t;
    }
    grad[si] = (dim / n0) * g;
    floe_share_[as_size(i - fluid.begin)] = to_force * from_floes;
  });
  if (floe_all.size() == 0) return;
  Vec3 total = Vec3::Zero();  // fixed order: the same digits on any number of threads
  const auto owned = as_size(ctx.layout().owned_range(systems::ParticleKind::Fluid).size());  // ghosts: their owner's
  for (std::size_t i = 0; i < owned; ++i) total += floe_share_[i];
  ctx.report("fluid_force_from_floes_x", total.x(), engine::OverRanks::Sum);
  if (dim == 3) ctx.report("fluid_force_from_floes_y", total.y(), engine::OverRanks::Sum);
  ctx.report("fluid_force_from_floes_z", total.z(), engine::OverRanks::Sum);
}

}  // namespace systems::mps
