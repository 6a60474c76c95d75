// SPDX-License-Identifier: MIT
#include "systems/mps/pressure_poisson.hpp"

#include "engine/store/core_components.hpp"
#include "systems/common/parallel.hpp"
#include "systems/components/particle_kind.hpp"

#include <cmath>
#include <chrono>

namespace systems::mps {

using systems::ParticleKind;

PressurePoisson::PressurePoisson(engine::SystemArgs& a) : fluid_(common::FluidParameters::read(a)) {
  auto& p = a.params;
  // 1e-6: the PPE tolerance study (docs/accuracy.md, "PPE tolerance"): below a tenth of the
  // discretisation error of every observable studied, 27 % fewer iterations than 1e-8.
  tolerance_ = p.get_real("tolerance", 1e-6, engine::Bounds::open_closed(0.0, 1.0), "relative residual |r| / |b| to reach");
  max_iterations_ = p.get_int("max_iterations", 2000, engine::Bounds::closed(1, 1e7), "CG iterations before failing");
  compressibility_ = p.get_real("compressibility", 1e-8, engine::Bounds::open_closed(0.0, 1e-3),
                                 "alpha_c of Eq. 14 [m s^2/kg] (the paper: 1e-9 to 1e-8; 0 would leave a particle without "
                                 "pressure neighbours with a zero PPE diagonal)");
  relaxation_ = p.get_real("relaxation", 0.01, engine::Bounds::open_closed(0.0, 1.0), "gamma of Eq. 14");
  clamp_negative_ = p.get_bool("clamp_negative", true,
                               "set negative pressures to 0 after the solve (see the class documentation)");
  const std::string preconditioner = p.get_choice("preconditioner", "amg", {"amg", "jacobi", "none"}, "CG preconditioner");
  preconditioner_ = preconditioner == "amg"      ? Preconditioner::Amg
                    : preconditioner == "jacobi" ? Preconditioner::Jacobi
                                                 : Preconditioner::None;
  const common::AggregationAmg::Options amg;  // the AMG's own defaults are the keys' defaults
  amg_options_.jacobi_weight = p.get_real("amg_jacobi_weight", amg.jacobi_weight, engine::Bounds::open_closed(0.0, 1.0),
                                          "damping of the AMG's Jacobi smoother");
  amg_options_.over_correction = p.get_real("amg_over_correction", amg.over_correction, engine::Bounds::closed(1.0, 1.95),
                                            "scale of the AMG's coarse-grid correction");
  amg_options_.sweeps = static_cast<int>(p.get_int("amg_sweeps", amg.sweeps, engine::Bounds::closed(1, 4),
                                                   "Jacobi sweeps before and after each coarse correction"));
  cell_size_ = 2.0 * a.scene.spacing;
  origin_ = a.scene.domain_min;
}

PressurePoisson::RowConstants PressurePoisson::row_constants(double dt) const {
  const double rho = fluid_.density;
  return {fluid_.kernel.laplacian_factor(), rho * compressibility_ / (dt * dt), relaxation_ * rho / (dt * dt),
          fluid_.kernel.n0};
}

std::string PressurePoisson::describe() const {
  const char* pc = preconditioner_ == Preconditioner::Amg ? "amg" : preconditioner_ == Preconditioner::Jacobi ? "jacobi" : "none";
  return fmt::format("PCG ({}), tolerance {:.1e}, alpha_c = {:.1e}, gamma = {}", pc, tolerance_,
                     compressibility_, relaxation_);
}

void PressurePoisson::declare(engine::AccessList& a) const {
  a.read<engine::Clock>()
      .read<engine::Position>()
      .read<Interactions>()
      .read<NumberDensity>()
      .read<FreeSurface>()
      .write<Pressure>();
}

void PressurePoisson::assemble(engine::StepContext& ctx) {
  const auto& inter = ctx.resource<Interactions>();
  const auto nd = ctx.read<NumberDensity>();
  const auto surface = ctx.read<FreeSurface>();
  const std::size_t n = ctx.layout().size();
  const auto rows = ctx.range(ParticleKind::Fluid, ParticleKind::Wall);
  const auto floe = ctx.range(ParticleKind::FloeWall);
  // A dry wall (FreeSurface::kDry) is not in contact with the fluid: no pressure, as a dummy.
  auto has_pressure = [&](Index j) {
    return (rows.contains(j) || floe.contains(j)) && surface[as_size(j)] != FreeSurface::kDry;
  };

  // Unknowns: pressure particles off the free surface, numbered in store order.
  row_of_.assign(n, -1);
  particle_of_.clear();
  for (Index i = 0; i < static_cast<Index>(n); ++i)
    if (has_pressure(i) && !surface[as_size(i)]) {
      row_of_[as_size(i)] = static_cast<Index>(particle_of_.size());
      particle_of_.push_back(i);
    }
  const Index m = static_cast<Index>(particle_of_.size());
  row_nnz_.resize(as_size(m));
  common::parallel_range(0, m, [&](Index u) {
    const auto si = as_size(particle_of_[as_size(u)]);
    Index c = 0;
    for (std::size_t k = inter.begin(si); k < inter.end(si); ++k) c += row_of_[as_size(inter.index[k])] >= 0;
    row_nnz_[as_size(u)] = c;
  });
  row_start_.resize(as_size(m) + 1);
  row_start_[0] = 0;
  for (Index u = 0; u < m; ++u)
    row_start_[as_size(u) + 1] = row_start_[as_size(u)] + as_size(row_nnz_[as_size(u)]);
  cols_.resize(row_start_.back());
  vals_.resize(row_start_.back());
  diag_.resize(as_size(m));
  inv_diag_.resize(as_size(m));
  b_.resize(as_size(m));

  const RowConstants k = row_constants(ctx.clock().dt);
  // -(Eq. 14):  sum_j a w_ij (P_i - P_j) + c P_i = gamma rho / dt^2 (n_i - n0) / n0.
  common::parallel_range(0, m, [&](Index u) {
    const auto su = as_size(u);
    const auto si = as_size(particle_of_[su]);
    std::size_t out = row_start_[su];
    const double d = row(inter, si, k, has_pressure, [&](Index j, double value) {
      const Index col = row_of_[as_size(j)];
      if (col >= 0) {
        cols_[out] = col;
        vals_[out] = value;
        ++out;
      }  // else j is on the free surface: P_j = 0
    });
    diag_[su] = d;
    inv_diag_[su] = 1.0 / d;
    b_[su] = rhs(k, nd[si]);
  });
  if (preconditioner_ == Preconditioner::Amg) {
    const auto pos = ctx.read<engine::Position>();
    cells_.resize(as_size(m));
    common::parallel_range(0, m, [&](Index u) {
      const Vec3 g = (pos[as_size(particle_of_[as_size(u)])] - origin_) / cell_size_;
      cells_[as_size(u)] = {static_cast<std::int32_t>(std::floor(g.x())), static_cast<std::int32_t>(std::floor(g.y())),
                                             static_cast<std::int32_t>(std::floor(g.z()))};
    });
    auto ta = std::chrono::steady_clock::now();
    amg_.setup(row_start_, cols_, vals_, diag_, cells_, amg_options_);
    ctx.report("ppe_amg_setup_s", std::chrono::duration<double>(std::chrono::steady_clock::now()-ta).count(), engine::OverRanks::Same);
    ctx.report("ppe_amg_levels", amg_.levels(), engine::OverRanks::Same);
  }
}

double PressurePoisson::apply(const std::vector<double>& x, std::vector<double>& y) const {
  // y = A x, and x.y in the same pass (CG needs p.Ap next; a deterministic sum).
  return common::parallel_sum(0, static_cast<Index>(diag_.size()), [&](Index u) {
    const auto su = as_size(u);
    double s = diag_[su] * x[su];
    for (std::size_t k = row_start_[su]; k < row_start_[su + 1]; ++k) s += vals_[k] * x[as_size(cols_[k])];
    y[su] = s;
    return x[su] * s;
  });
}

int PressurePoisson::solve(engine::StepContext& ctx) {
  const Index m = static_cast<Index>(diag_.size());
  const auto sm = as_size(m);
  x_.resize(sm), r_.resize(sm), z_.resize(sm), p_.resize(sm), q_.resize(sm);
  const bool jacobi = preconditioner_ == Preconditioner::Jacobi, amg = preconditioner_ == Preconditioner::Amg;
  {
    const auto pressure = ctx.read<Pressure>();
    common::parallel_range(0, m, [&](Index u) { x_[as_size(u)] = pressure[as_size(particle_of_[as_size(u)])]; });
  }
  const double bnorm = std::sqrt(common::parallel_sum(0, m, [&](Index u) { return b_[as_size(u)] * b_[as_size(u)]; }));
  if (bnorm == 0.0) {
    std::fill(x_.begin(), x_.end(), 0.0);
    residual_ = 0.0;
    return 0;
  }
  apply(x_, q_);
  common::parallel_range(0, m, [&](Index u) {
    const auto s = as_size(u);
    r_[s] = b_[s] - q_[s];
    z_[s] = jacobi ? r_[s] * inv_diag_[s] : r_[s];
  });
  if (amg) amg_.apply(r_, z_);
  double rz = common::parallel_sum(0, m, [&](Index u) {
    const auto s = as_size(u);
    p_[s] = z_[s];
    return r_[s] * z_[s];
  });
  double rnorm = std::sqrt(common::parallel_sum(0, m, [&](Index u) { return r_[as_size(u)] * r_[as_size(u)]; }));
  int it = 0;
  const double target = tolerance_ * bnorm;
  while (rnorm > target && it < max_iterations_) {
    const double pq = apply(p_, q_);
    if (!(pq > 0.0) || !std::isfinite(pq)) break;
    const double alpha = rz / pq;
    // One pass: update x and r, precondition, and reduce r.z and r.r together.
    struct Pair {
      double rz = 0.0, rr = 0.0;
    };
    const Pair red = oneapi::tbb::parallel_deterministic_reduce(
        oneapi::tbb::blocked_range<Index>(0, m, common::kGrain), Pair{},
        [&](const auto& rg, Pair acc) {
          for (Index u = rg.begin(); u != rg.end(); ++u) {
            const auto s = as_size(u);
            x_[s] += alpha * p_[s];
            r_[s] -= alpha * q_[s];
            if (!amg) {  // the AMG writes z itself, and returns r.z
              z_[s] = jacobi ? r_[s] * inv_diag_[s] : r_[s];
              acc.rz += r_[s] * z_[s];
            }
            acc.rr += r_[s] * r_[s];
          }
          return acc;
        },
        [](Pair a, Pair b) { return Pair{a.rz + b.rz, a.rr + b.rr}; });
    rnorm = std::sqrt(red.rr);
    ++it;
    // Converged: x is final, and the V-cycle that would precondition the next direction is not
    // needed (it was applied before this test and thrown away, one cycle of every solve).
    if (rnorm <= target) break;
    double rz_new = red.rz;
    if (amg) rz_new = amg_.apply(r_, z_);
    const double beta = rz_new / rz;
    rz = rz_new;
    common::parallel_range(0, m, [&](Index u) {
      const auto s = as_size(u);
      p_[s] = z_[s] + beta * p_[s];
    });
  }
  residual_ = rnorm / bnorm;
  if (!std::isfinite(residual_))
    ctx.fail("PPE solution is not finite ({} unknowns); the time step or the particle distribution is broken", m);
  if (rnorm > target)
    ctx.fail("PPE did not converge: relative residual {:.3e} after {} iterations (tolerance {:.1e}, {} unknowns); "
             "raise [system.\"mps/pressure_poisson\"] max_iterations or check the scene",
             residual_, it, tolerance_, m);
  return it;
}

void PressurePoisson::run(engine::StepContext& ctx) {
  auto t0 = std::chrono::steady_clock::now();
  assemble(ctx);
  auto t1 = std::chrono::steady_clock::now();
  iterations_ = solve(ctx);
  auto t2 = std::chrono::steady_clock::now();
  // One process only (the distributed PPE is pressure_poisson_distributed): Same is the value.
  ctx.report("ppe_assemble_s", std::chrono::duration<double>(t1-t0).count(), engine::OverRanks::Same);
  ctx.report("ppe_solve_s", std::chrono::duration<double>(t2-t1).count(), engine::OverRanks::Same);
  auto pressure = ctx.write<Pressure>();
  std::fill(pressure.begin(), pressure.end(), 0.0);
  common::parallel_range(0, static_cast<Index>(particle_of_.size()), [&](Index u) {
    const double x = x_[as_size(u)];
    pressure[as_size(particle_of_[as_size(u)])] = clamp_negative_ ? std::max(x, 0.0) : x;
  });
  ctx.report("ppe_iterations", iterations_, engine::OverRanks::Same);
  ctx.report("ppe_residual", residual_, engine::OverRanks::Same);
  ctx.report("ppe_unknowns", static_cast<double>(particle_of_.size()), engine::OverRanks::Same);
}

}  // namespace systems::mps
