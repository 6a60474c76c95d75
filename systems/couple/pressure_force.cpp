// SPDX-License-Identifier: MIT
#include "systems/couple/pressure_force.hpp"

#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/components/dem.hpp"
#include "systems/components/mps.hpp"
#include "systems/common/kernel.hpp"
#include "systems/mps/pressure_gradient.hpp"
#include "systems/components/particle_kind.hpp"
#include "systems/common/rank_records.hpp"

#include <cmath>

namespace systems::couple {

using engine::Mat3;

PressureForce::PressureForce(engine::SystemArgs& a)
    : l0_(a.scene.spacing), dim_(a.scene.dimension), ranks_(a.scene.ranks), gravity_(a.scene.gravity) {
  const auto fluid = common::FluidParameters::read(a);
  density_ = fluid.density, n0_ = fluid.kernel.n0;
  auto gradient_params = a.root.table("system", "").table("mps/pressure_gradient", "");
  pair_reaction_ = mps::CorrectedPressureGradient::read_conservative(gradient_params);
  at_particles_ = a.params.get_choice("pressure_at", "faces", {"faces", "particles"},
                                      "faces: each wall particle's exposed lattice faces, P carried to the face centre "
                                      "(floe; exact on a hydrostatic field); particles: Eq. 30 as written, P_k (l0)^(d-1) n_k "
                                      "at the particle (a block of height H feels about (H - l0)/H of its buoyancy)") == "particles";
  collision_reaction_ = a.params.get_bool(
      "collision_reaction", true,
      "true: the floes also take the momentum the fluid's collisions with their particles exchange (mps/collision, "
      "Eqs. 11-13), so fluid and floes conserve momentum; false: the pressure alone, as Eq. 30 (docs/validation.md, "
      "\"The push on a body\")");
  // Read only where it applies (the face sum), and refused where given for the other two forms.
  if (!at_particles_ && !pair_reaction_)
    surface_head_ = a.params.get_bool(
        "surface_head", false,
        "add rho |g| l0/2 to each wet face: the hydrostatic head of the half spacing between the surface particles' "
        "centres, where the PPE puts P = 0, and the water's top (false: the PPE's pressure as solved)");
  else if (a.params.has("surface_head"))
    a.params.fail("surface_head", "applies to pressure_at = \"faces\" with the default pressure gradient only (Eq. 30 as "
                                  "written and the conservative pair reaction take the PPE's pressure as solved): leave it out");
  if (at_particles_ && pair_reaction_)
    a.params.fail("pressure_at", "\"particles\" is Eq. 30's sum over the wall particles; with [system.\"mps/pressure_gradient\"] "
                                 "form = \"conservative\" the floe takes the pair reaction instead: leave pressure_at out");
}

std::string PressureForce::describe() const {
  const std::string collisions = collision_reaction_ ? "; plus the reaction of the fluid's collisions with the floes (collision_reaction)" : "";
  if (pair_reaction_) return "the reaction of the fluid's pair forces (form = \"conservative\")" + collisions;
  return (at_particles_ ? "pressure_at = \"particles\": Eq. 30 as written, F_h = -sum_k P_k (l0)^(d-1) n_k"
                        : std::string("pressure_at = \"faces\": P carried to each exposed lattice face, P_face = P_k + rho (g - a).n l0/2") +
                              (surface_head_ ? " + rho |g| l0/2 (surface_head)" : "")) +
         collisions;
}

void PressureForce::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<engine::Kind>().read<Pressure>().read<WallArea>().write<engine::BodyStore>();
  if (at_particles_) a.read<WallNormal>();
  if (pair_reaction_) a.read<Interactions>();
  if (collision_reaction_) a.read<FloeCollisions>();
  engine::declare_communication(a, ranks_);
}

void PressureForce::setup(engine::StepContext& ctx) {
  // Which bodies are floes, from the whole scene (on several ranks a rank may hold none of a
  // floe's particles and must still take part in its sum).
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  const auto kind = ctx.read<engine::Kind>();
  floe_.assign(bodies.size(), 0);
  for (std::size_t b = 0; b < bodies.size(); ++b)
    floe_[b] = !bodies[b].particles.empty() &&
               static_cast<systems::ParticleKind>(kind[as_size(bodies[b].particles.front())]) == systems::ParticleKind::FloeWall;
}

void PressureForce::sum_over_ranks(engine::StepContext& ctx) {
  auto& store = ctx.resource_mut<engine::BodyStore>();
  const std::size_t hydro = store.channel(kHydroLoad);
  constexpr std::size_t kWidth = 7;  // body, force, torque
  std::vector<double> mine;
  for (std::size_t b = 0; b < store.bodies.size(); ++b) {
    const auto& l = store.bodies[b].loads[hydro];
    if (l.force != Vec3::Zero() || l.torque != Vec3::Zero())
      mine.insert(mine.end(), {static_cast<double>(b), l.force.x(), l.force.y(), l.force.z(), l.torque.x(), l.torque.y(), l.torque.z()});
  }
  const auto merged = common::merge_over_ranks(ctx, mine, kWidth, [](std::span<double> a, std::span<const double> b) {
    for (std::size_t k = 1; k < a.size(); ++k) a[k] += b[k];
  });
  for (auto& b : store.bodies) b.loads[hydro] = {};
  for (std::size_t r = 0; r < merged.size(); r += kWidth)
    store.bodies[static_cast<std::size_t>(merged[r])].loads[hydro] = {Vec3(merged[r + 1], merged[r + 2], merged[r + 3]),
                                                                       Vec3(merged[r + 4], merged[r + 5], merged[r + 6])};
}

void PressureForce::run(engine::StepContext& ctx) {
  if (pair_reaction_) {
    pair_reaction(ctx);
  } else {
    wall_pressure(ctx);
  }
  if (collision_reaction_) add_collision_reaction(ctx);
  if (ctx.ranks() > 1) sum_over_ranks(ctx);
  Vec3 total = Vec3::Zero();
  const auto& store = ctx.resource<engine::BodyStore>();
  const std::size_t hydro = store.channel(kHydroLoad);
  for (const auto& b : store.bodies) total += b.loads[hydro].force;
  // The bodies' loads are summed over the ranks above: the same on every rank.
  ctx.report("floe_force_x", total.x(), engine::OverRanks::Same);
  if (dim_ == 3) ctx.report("floe_force_y", total.y(), engine::OverRanks::Same);
  ctx.report("floe_force_z", total.z(), engine::OverRanks::Same);
}

void PressureForce::pair_reaction(engine::StepContext& ctx) {
  auto& store = ctx.resource_mut<engine::BodyStore>();
  auto& bodies = store.bodies;
  const std::size_t hydro = store.channel(kHydroLoad);
  const auto& inter = ctx.resource<Interactions>();
  const auto pos = ctx.read<engine::Position>();
  const auto p = ctx.read<Pressure>();
  const auto fluid = ctx.layout().owned_range(systems::ParticleKind::Fluid);  // each pair once over the ranks
  const auto floe_wall = ctx.range(systems::ParticleKind::FloeWall);
  const auto floe_all = map_floe_particles(ctx);
  for (auto& b : bodies) b.loads[hydro] = {};
  // Serial over fluid rows in row order: the sums are the same digits on any number of threads,
  // and fluid-floe pairs are a small part of the step (the row scan is a few ms at 10^5 rows).
  const double to_force = std::pow(l0_, dim_) * dim_ / n0_;  // the reaction: +V d/n0 (pair term)
  for (engine::Index i = fluid.begin; i < fluid.end; ++i) {
    const auto si = as_size(i);
    for (std::size_t k = inter.begin(si); k < inter.end(si); ++k) {
      const engine::Index j = inter.index[k];
      if (!floe_all.contains(j)) continue;
      const int b = body_of_[as_size(j - floe_all.begin)];
      if (b < 0) continue;
      const auto sj = as_size(j);
      const bool has_p = floe_wall.contains(j);  // inner particles mirror P_i
      const Vec3 f = to_force * mps::CorrectedPressureGradient::conservative_pair(p[si], p[sj], has_p, pos[sj] - pos[si], inter.weight[k], l0_);
      auto& body = bodies[as_size(b)];
      body.loads[hydro].force += f;
      body.loads[hydro].torque += (pos[sj] - body.com).cross(f);
    }
  }
}

engine::IndexRange PressureForce::map_floe_particles(engine::StepContext& ctx) {
  const auto& bodies = ctx.resource<engine::BodyStore>().bodies;
  const auto floe_all = ctx.range(systems::ParticleKind::FloeWall, systems::ParticleKind::FloeInner);
  // Which body each floe particle belongs to (bodies keep their rows, but rebuild: it is cheap).
  body_of_.assign(as_size(floe_all.size()), -1);
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (engine::Index i : bodies[b].particles)
      if (floe_all.contains(i)) body_of_[as_size(i - floe_all.begin)] = static_cast<int>(b);
  return floe_all;
}

void PressureForce::add_collision_reaction(engine::StepContext& ctx) {
  // The momentum each floe particle took in this step's collisions, as a force over the fluid
  // step (F dt = the impulse, which dem/subcycle spreads evenly over the sub-steps) and its
  // torque about the centre of mass at the particle.
  const auto floe_all = map_floe_particles(ctx);
  const auto& record = ctx.resource<FloeCollisions>();
  const auto pos = ctx.read<engine::Position>();
  auto& store = ctx.resource_mut<engine::BodyStore>();
  const std::size_t hydro = store.channel(kHydroLoad);
  const double dt = ctx.clock().dt;
  for (std::size_t k = 0; k < record.particle.size(); ++k) {
    const engine::Index j = record.particle[k];
    if (!floe_all.contains(j)) continue;
    const int b = body_of_[as_size(j - floe_all.begin)];
    if (b < 0 || !floe_[as_size(b)]) continue;
    auto& body = store.bodies[as_size(b)];
    const Vec3 f = record.momentum[k] / dt;
    body.loads[hydro].force += f;
    body.loads[hydro].torque += (pos[as_size(j)] - body.com).cross(f);
  }
}

Vec3 PressureForce::mean_acceleration(const engine::Body& b, std::size_t index, double now) const {
  if (b.motion != engine::BodyMotion::Free || index >= last_velocity_.size()) return Vec3::Zero();
  const double span = now - last_time_;
  return span > 0.0 ? Vec3((b.velocity - last_velocity_[index]) / span) : Vec3::Zero();
}

void PressureForce::wall_pressure(engine::StepContext& ctx) {
  auto& store = ctx.resource_mut<engine::BodyStore>();
  auto& bodies = store.bodies;
  const std::size_t hydro = store.channel(kHydroLoad);
  const auto pos = ctx.read<engine::Position>();
  const auto p = ctx.read<Pressure>();
  const auto area = ctx.read<WallArea>();
  const auto normal = at_particles_ ? ctx.read<WallNormal>() : decltype(ctx.read<WallNormal>()){};
  const double face = std::pow(l0_, dim_ - 1);
  const auto owned = ctx.layout().owned_range(systems::ParticleKind::FloeWall);  // all of them on one process
  for (auto& b : bodies) {
    if (!floe_[as_size(&b - bodies.data())]) continue;  // tanks and boxes: their force is not needed
    // Pressure gradient of the fluid moving with the wall, in the body frame.
    const Vec3 g_eff = gravity_ - mean_acceleration(b, as_size(&b - bodies.data()), ctx.clock().time);
    const Mat3 r = b.orientation.toRotationMatrix();
    const Vec3 head = density_ * 0.5 * l0_ * (r.transpose() * g_eff);  // rho (g - a) l0/2, body frame
    const double datum = surface_head_ ? density_ * 0.5 * l0_ * gravity_.norm() : 0.0;  // rho |g| l0/2
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (engine::Index i : b.particles) {
      const auto si = as_size(i);
      if (!owned.contains(i)) continue;  // inner particles, and another rank's wall particles
      if (at_particles_) {  // Eq. 30 as written: one area l0^(d-1) along the particle's normal, at P_k
        const Vec3 df = -face * p[si] * (r * normal[si]);
        f += df;
        t += (pos[si] - b.com).cross(df);
        continue;
      }
      const Vec3& a = area[si];
      // sum over the exposed faces n_f of P_face n_f, P_face = P_k + datum + head . n_f (wet only)
      Vec3 pn = p[si] * a;
      if (p[si] > 0.0)
        for (int ax = 0; ax < 3; ++ax)
          if (a[ax] != 0.0) pn[ax] += datum * a[ax] + std::abs(a[ax]) * head[ax];
      const Vec3 df = -face * (r * pn);
      f += df;
      t += (pos[si] - b.com).cross(df);
    }
    b.loads[hydro] = {f, t};
  }
  // The velocities this step's pressure was solved with: the next step's mean acceleration.
  last_velocity_.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) last_velocity_[i] = bodies[i].velocity;
  last_time_ = ctx.clock().time;
}

}  // namespace systems::couple
