// SPDX-License-Identifier: MIT
#include "systems/mps/pressure_gradient.hpp"

#include "engine/store/core_components.hpp"
#include "systems/mps/parallel.hpp"

#include <Eigen/LU>

namespace systems::mps {
constexpr double kDetTol = 1e-3;  // det(C) relative to (tr C / 3)^3 below which C counts as singular

PressureGradientOp::PressureGradientOp(engine::SystemArgs& a) : fluid_(FluidParameters::read(a)) {
  stabilise_ = a.params.get_bool("minimum_pressure", true, "use P^_i = min over the neighbourhood (Eq. 18)");
}

void PressureGradientOp::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Pressure>().read<Interactions>().write<PressureGradient>();
}

Vec3 PressureGradientOp::gradient(std::size_t i, std::span<const Vec3> pos, std::span<const double> p,
                                  const Interactions& inter, engine::IndexRange pressure_rows,
                                  engine::IndexRange floe_rows, int dim, double n0, bool stabilise) {
  auto has_pressure = [&](Index j) { return pressure_rows.contains(j) || floe_rows.contains(j); };
  double pmin = p[i];
  if (stabilise)
    for (std::size_t k = inter.begin(i); k < inter.end(i); ++k) {
      const Index j = inter.index[k];
      if (has_pressure(j)) pmin = std::min(pmin, p[static_cast<std::size_t>(j)]);
    }
  engine::Mat3 c = engine::Mat3::Zero();
  Vec3 g = Vec3::Zero();
  for (std::size_t k = inter.begin(i); k < inter.end(i); ++k) {
    const Index j = inter.index[k];
    if (!has_pressure(j)) continue;
    const auto sj = static_cast<std::size_t>(j);
    const Vec3 rij = pos[sj] - pos[i];
    const double r2 = rij.squaredNorm();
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

void PressureGradientOp::run(engine::StepContext& ctx) {
  const auto& inter = ctx.resource<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  const auto p = ctx.read<Pressure>();
  auto grad = ctx.write<PressureGradient>();
  const auto fluid = ctx.range(engine::ParticleKind::Fluid);
  const auto rows = ctx.range(engine::ParticleKind::Fluid, engine::ParticleKind::Wall);
  const auto floe = ctx.range(engine::ParticleKind::FloeWall);
  const int dim = ctx.scene().dimension;
  const double n0 = fluid_.kernel.n0;
  parallel_range(fluid.begin, fluid.end, [&](Index i) {
    grad[static_cast<std::size_t>(i)] = gradient(static_cast<std::size_t>(i), pos, p, inter, rows, floe, dim, n0, stabilise_);
  });
}

}  // namespace systems::mps
