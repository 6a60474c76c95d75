// SPDX-License-Identifier: MIT
#pragma once
#include "engine/core/types.hpp"

#include <array>
#include <cstdint>
#include <string_view>

namespace engine {

/// What a particle is. The store keeps each kind in one contiguous index range, in this order,
/// so a system that works on fluid only iterates `store.range(ParticleKind::Fluid)` without a
/// branch per particle. Reordering (sorting by cell) happens inside a kind's range only.
///   Fluid      - water particles (MPS).
///   Wall       - the boundary layer in contact with the fluid; its pressure is solved.
///   Dummy      - layers behind the wall layer; they only complete the number density.
///   FloeWall   - the shell of a free rigid body (wall particle of the floe).
///   FloeInner  - the particles inside a free rigid body (complete the number density).
enum class ParticleKind : std::uint8_t { Fluid = 0, Wall = 1, Dummy = 2, FloeWall = 3, FloeInner = 4 };

inline constexpr std::size_t kParticleKindCount = 5;
inline constexpr std::array<std::string_view, kParticleKindCount> kParticleKindNames = {
    "fluid", "wall", "dummy", "floe_wall", "floe_inner"};

constexpr std::string_view to_string(ParticleKind k) {
  return kParticleKindNames[as_size(k)];
}

}  // namespace engine
