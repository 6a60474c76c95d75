// SPDX-License-Identifier: MIT
#pragma once
/// @file Components and resources of the MPS fluid solver.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"
#include "engine/store/state.hpp"
#include "engine/store/uninitialised.hpp"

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
/// 1 where NPCD marks the particle as free surface (Eqs. 28-29), kDry for a wall or floe-wall
/// particle with no fluid within r_e (no pressure that step), else 0.
struct FreeSurface : engine::Component<std::uint8_t> {
  static constexpr std::uint8_t kDry = 2;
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

/// Where the rows of a pair list live. Rows come in chunks of kRowsPerChunk consecutive
/// particles; chunk c owns entries [c * chunk_capacity, (c + 1) * chunk_capacity) of the arrays
/// and fills its rows from the start of that room, so row i is [begin(i), end(i)) and a chunk
/// can be built on its own thread with no count pass and no copy into one compact array. The
/// arrays are uninitialised (engine/store/uninitialised.hpp): the room a chunk does not use
/// is address space, not memory, so a list costs the entries it holds (each chunk rounded up
/// to a page), where a per-chunk buffer and a compact copy cost twice that.
struct PairRowLayout {
  static constexpr std::size_t kRowsPerChunk = 512;
  std::vector<std::size_t> offsets;  ///< first entry of row i
  std::vector<Index> count;          ///< entries of row i
  std::size_t chunk_capacity = 0;    ///< entries reserved for each chunk
  std::size_t entries = 0;           ///< entries held, all rows
  std::size_t begin(std::size_t i) const { return offsets[i]; }
  std::size_t end(std::size_t i) const { return offsets[i] + as_size(count[i]); }
  std::size_t rows() const { return count.size(); }
  std::size_t chunks() const { return (rows() + kRowsPerChunk - 1) / kRowsPerChunk; }
  std::size_t chunk_base(std::size_t c) const { return c * chunk_capacity; }
  std::size_t reserved() const { return chunks() * chunk_capacity; }
};

/// All pairs closer than cutoff = r_e + skin (one row per particle; rows of dummy and inner
/// particles are empty). Built by neighbour/cell_list, valid while no particle has moved more
/// than skin/2 since; every operator of the step reuses it.
struct NeighbourList : PairRowLayout {
  static constexpr std::string_view kName = "neighbour_list";
  engine::UninitialisedVector<Index> index;
  double cutoff = 0.0, skin = 0.0;
  /// How far beyond its slab a rank must hold the other ranks' particles (the halo) for its rows
  /// to be those of one process: the cut-off for the pairs, but the test of which wall particles
  /// get a row looks at whole cells, (k + 1) cells of cutoff / k around the particle [m].
  double halo_width = 0.0;
  long builds = 0, sorts = 0;
  /// Set by load(): the list is to be rebuilt from the positions of its last build
  /// (PositionAtNeighbourBuild, a checkpointed column) before it is used.
  bool restored = false;
  /// Set by parallel/migrate in a run on several ranks: it has rebuilt the halo, so the list is
  /// rebuilt now (there the ranks decide together; the list never rebuilds on its own).
  bool rebuild_requested = false;
  // The next build and the next sort come at the same step as in an uninterrupted run only if
  // the list and its counters are the ones it had. The counters are saved; the list is not:
  // building it again from the positions it was built from gives the same rows, entry for
  // entry (the binning is a stable sort by index and nothing reorders particles between
  // builds), so a checkpoint needs no copy of the largest structure of a step.
  void save(engine::StateSection& out) const {
    out.put("cutoff", cutoff), out.put("skin", skin), out.put("builds", builds), out.put("sorts", sorts);
  }
  void load(const engine::StateSection& in) {
    // Checkpoints written before the list was rebuilt on load also hold "offsets" and
    // "index": the same rows the rebuild gives, left unread.
    cutoff = in.get<double>("cutoff"), skin = in.get<double>("skin");
    builds = in.get<long>("builds"), sorts = in.get<long>("sorts");
    offsets.clear(), count.clear(), entries = 0;
    restored = true;
  }
};

/// The momentum this step's collisions (mps/collision, Eqs. 11-13) gave the floes' particles,
/// one entry per floe particle a fluid particle this process owns collided with: the particle's
/// row and -m du of the fluid particle's share [kg m/s]. Written by mps/collision whenever the
/// scene has floes; couple/pressure_force adds it to the floes' load with `collision_reaction`.
struct FloeCollisions {
  static constexpr std::string_view kName = "floe_collisions";
  std::vector<Index> particle;
  std::vector<Vec3> momentum;
  void clear() { particle.clear(), momentum.clear(); }
};

/// The pairs of this step that interact (|r_ij| < r_e at the positions after collision) and their
/// kernel weights w_ij (Eq. 8). Built by mps/number_density; read by the free-surface test, the
/// PPE and the pressure gradient, so the kernel is evaluated once per pair and step. Laid out
/// chunk by chunk like the neighbour list (the same chunks and room: a row never holds more than
/// its list row), each chunk's rows packed from the start of its room, so it holds only the
/// ~60 % of the list's entries that lie inside r_e.
struct Interactions : PairRowLayout {
  static constexpr std::string_view kName = "interactions";
  engine::UninitialisedVector<Index> index;
  engine::UninitialisedVector<double> weight;
};

}  // namespace systems
