// SPDX-License-Identifier: MIT
#pragma once
/// @file The few components the engine itself needs (scene building, sorting, output).
/// Physics components live in systems/components/.
#include "engine/core/types.hpp"
#include "engine/store/component.hpp"

namespace engine {

/// Position r [m].
struct Position : Component<Vec3> {
  static constexpr std::string_view kName = "position";
  static constexpr std::string_view kUnits = "m";
  static constexpr bool kOutput = true;
};
/// Velocity u [m/s].
struct Velocity : Component<Vec3> {
  static constexpr std::string_view kName = "velocity";
  static constexpr std::string_view kUnits = "m/s";
  static constexpr bool kOutput = true;
};
/// The particle's kind number (the kinds the systems declare; store.kind_name() names it).
struct Kind : Component<std::uint8_t> {
  static constexpr std::string_view kName = "kind";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};
/// Index of the body a particle belongs to in BodyStore, -1 for fluid.
struct BodyId : Component<std::int32_t> {
  static constexpr std::string_view kName = "body";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};
/// Position of a rigid-body particle in its body's frame, relative to the centre of mass [m]
/// (zero for fluid and for fixed or prescribed solids).
struct BodyOffset : Component<Vec3> {
  static constexpr std::string_view kName = "body_offset";
  static constexpr std::string_view kUnits = "m";
};
/// Persistent particle number, unchanged by reordering (used in messages and output).
struct ParticleId : Component<std::int32_t> {
  static constexpr std::string_view kName = "particle_id";
  static constexpr std::string_view kUnits = "1";
  static constexpr bool kOutput = true;
};

}  // namespace engine
