// SPDX-License-Identifier: MIT
#pragma once
/// @file Outward normals and face flags of the solids' wall particles (paper §4.2, rules after
/// Eq. 19: "the number of neighbour solid particles is used as the criterion to identify if a
/// particle belongs to a face").
///
/// Each solid is a set of lattice points (in its body frame for a free body, in the world for
/// fixed and prescribed solids). For a wall particle, count the same-body particles among its
/// lattice neighbours within sqrt(2) l0 (18 in 3D, 8 in 2D for a particle inside the solid):
///   * a face particle misses one side: 13 of 18 (3D), 5 of 8 (2D) -> face;
///   * a convex edge has 9 (3D), a corner 6 (3D) or 3 (2D); a concave edge (inside corner of a
///     tank) has more than 13 -> none of them is a face.
/// The outward normal is minus the direction of the sum of the offsets to those neighbours: on
/// a face it is exactly the face normal; on an edge or corner it is the bisector (45 deg, or
/// the body diagonal), which is the best single normal there and what the coupling's pressure
/// force (Eq. 30) uses; the contact model uses it only for face particles (rules 1-2), edges
/// and corners fall to rule 3 (the centre-to-centre direction).
#include "engine/store/body_store.hpp"

#include <cstdint>
#include <span>

namespace systems::common {

/// Fills normal[i], face[i] and area[i] (the exposed cell faces, see WallArea) for every Wall
/// and FloeWall particle of every body (others get
/// zero). A floe's lattice is its body offsets (its own frame, whatever its motion), a tank's
/// or box's the world positions.
void compute_wall_normals(const engine::BodyStore& bodies, std::span<const engine::Vec3> position,
                          std::span<const engine::Vec3> body_offset, std::span<const std::uint8_t> kind, double l0,
                          int dimension, std::span<engine::Vec3> normal, std::span<std::uint8_t> face,
                          std::span<engine::Vec3> area);

}  // namespace systems::common
