// SPDX-License-Identifier: MIT
#include "systems/observe/probe_pressure.hpp"

#include "engine/store/core_components.hpp"
#include "systems/components/particle_kind.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>

#include <fmt/format.h>

namespace systems::observe {

using systems::ParticleKind;

ProbePressure::ProbePressure(engine::SystemArgs& a) : kernel_(common::FluidParameters::read(a).kernel), ranks_(a.scene.ranks) {
  name_ = a.params.require_string("name", "");
  at_ = a.params.require_vector("at", a.scene.dimension, "probe position [m]");
  for (int ax = 0; ax < 3; ++ax)
    if (!(a.scene.dimension == 2 && ax == 1) && (at_[ax] < a.scene.domain_min[ax] || at_[ax] > a.scene.domain_max[ax]))
      a.params.fail("at", fmt::format("the probe lies outside the domain along {} ({} m, domain {} to {} m): it would read 0 Pa",
                                      "xyz"[ax], at_[ax], a.scene.domain_min[ax], a.scene.domain_max[ax]));
}

void ProbePressure::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Pressure>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void ProbePressure::run(engine::StepContext& ctx) {
  const auto pos = ctx.read<engine::Position>();
  const auto p = ctx.read<Pressure>();
  const auto fluid = ctx.layout().owned_range(ParticleKind::Fluid);  // ghosts are other ranks' terms
  const int dim = ctx.scene().dimension;
  // Weighted least squares for P(x) = a + b . (r - x): normal equations of size 4 (y unused in 2D).
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  double sw = 0.0, swp = 0.0;
  int count = 0;
  for (Index i = fluid.begin; i < fluid.end; ++i) {
    const Vec3 d = pos[as_size(i)] - at_;
    const double w = kernel_.weight(d.norm());
    if (w <= 0.0) continue;
    const Eigen::Vector4d phi(1.0, d.x(), dim == 3 ? d.y() : 0.0, d.z());
    m.noalias() += w * phi * phi.transpose();
    rhs += w * p[as_size(i)] * phi;
    sw += w;
    swp += w * p[as_size(i)];
    ++count;
  }
  // The sums over all ranks: the normal equations, the weights and the count, in one reduction.
  if (ctx.ranks() > 1) {
    std::array<double, 23> sums{};
    std::copy(m.data(), m.data() + 16, sums.begin());
    std::copy(rhs.data(), rhs.data() + 4, sums.begin() + 16);
    sums[20] = sw, sums[21] = swp, sums[22] = count;
    ctx.all_sum(sums);
    std::copy(sums.begin(), sums.begin() + 16, m.data());
    std::copy(sums.begin() + 16, sums.begin() + 20, rhs.data());
    sw = sums[20], swp = sums[21], count = static_cast<int>(sums[22]);
  }
  double value = 0.0;
  if (count > 0) {
    if (dim == 2) m(2, 2) = 1.0;
    Eigen::FullPivLU<Eigen::Matrix4d> lu(m);
    value = (count >= dim + 2 && lu.rank() == 4) ? lu.solve(rhs)(0) : swp / sw;
  }
  ctx.resource_mut<engine::Observables>().set(name_, value);
}

}  // namespace systems::observe
