// SPDX-License-Identifier: MIT
#pragma once
/// @file Components and resources of the MPS fluid solver.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"
#include "engine/store/state.hpp"

#include <cstddef>
#include <vector>

namespace systems {

using engine::Index;
using engine::as_size;
using engine::Vec3;

/// Pressure P [Pa]: solved for fluid and wall particles (Eq. 14); zero on the free surface and
/// for dummy and inner particles.
struct Pressure : engine::Component<double> {
  static constexpr std::string_view kName = "pressure";
  static constexpr std::string_view kUnits = "Pa";
  static constexpr bool kOutput = true;
};
/// Particle number density n_i = sum_j w_ij (Eq. 9) [1], after prediction and collision.
struct NumberDensity : engine::Component<double> {
  static constexpr std::string_view kName = "number_density";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};
/// 1 where NPCD marks the particle as free surface (Eqs. 28-29), else 0.
struct FreeSurface : engine::Component<std::uint8_t> {
  static constexpr std::string_view kName = "free_surface";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};
/// Corrected pressure gradient <grad P>_i (Eq. 18) [Pa/m].
struct PressureGradient : engine::Component<Vec3> {
  static constexpr std::string_view kName = "pressure_gradient";
  static constexpr std::string_view kUnits = "Pa/m";
};
/// Scratch acceleration of the explicit step (viscosity + gravity, Eq. 5) [m/s^2].
struct ExplicitAcceleration : engine::Component<Vec3> {
  static constexpr std::string_view kName = "explicit_acceleration";
  static constexpr std::string_view kUnits = "m/s^2";
};
/// Velocity change of the collision model (Eq. 13) [m/s].
struct CollisionVelocityChange : engine::Component<Vec3> {
  static constexpr std::string_view kName = "collision_velocity_change";
  static constexpr std::string_view kUnits = "m/s";
};
/// Position when the neighbour list was last built (Verlet-skin bookkeeping) [m].
struct PositionAtNeighbourBuild : engine::Component<Vec3> {
  static constexpr std::string_view kName = "position_at_neighbour_build";
  static constexpr std::string_view kUnits = "m";
};

/// All pairs closer than cutoff = r_e + skin, in compressed rows (one row per particle; rows of
/// dummy and inner particles are empty). Built by neighbour/cell_list, valid while no particle
/// has moved more than skin/2 since; every operator of the step reuses it.
struct NeighbourList {
  static constexpr std::string_view kName = "neighbour_list";
  std::vector<std::size_t> offsets;  ///< row i is index[offsets[i] .. offsets[i+1])
  std::vector<Index> index;
  double cutoff = 0.0, skin = 0.0;
  long builds = 0, sorts = 0;
  // Checkpointed whole: the next build and the next sort come at the same step as in an
  // uninterrupted run only if the list and its counters are the ones it had.
  void save(engine::StateSection& out) const {
    out.put_vector_view("offsets", offsets), out.put_vector_view("index", index);  // ~30 entries a particle: no copy
    out.put("cutoff", cutoff), out.put("skin", skin), out.put("builds", builds), out.put("sorts", sorts);
  }
  void load(const engine::StateSection& in) {
    in.get_vector("offsets", offsets), in.get_vector("index", index);
    cutoff = in.get<double>("cutoff"), skin = in.get<double>("skin");
    builds = in.get<long>("builds"), sorts = in.get<long>("sorts");
  }
};

/// The pairs of this step that interact (|r_ij| < r_e at the positions after collision) and their
/// kernel weights w_ij (Eq. 8). Built by mps/number_density; read by the free-surface test, the
/// PPE and the pressure gradient, so the kernel is evaluated once per pair and step.
/// Row i is index/weight[offsets[i] .. offsets[i] + count[i]) (rows share the neighbour list's
/// offsets, so building them needs no allocation and no compaction pass).
struct Interactions {
  static constexpr std::string_view kName = "interactions";
  std::vector<std::size_t> offsets;
  std::vector<Index> count;
  std::vector<Index> index;
  std::vector<double> weight;
  std::size_t begin(std::size_t i) const { return offsets[i]; }
  std::size_t end(std::size_t i) const { return offsets[i] + as_size(count[i]); }
};

}  // namespace systems
