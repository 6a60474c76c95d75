// SPDX-License-Identifier: MIT
#pragma once
/// @file The particle kinds of floe's systems, in the order the store keeps their ranges
/// (registered by name in systems/register_builtin.cpp; engine/store/particle_kind.hpp).
///   Fluid      - water particles (MPS).
///   Wall       - the boundary layer in contact with the fluid; its pressure is solved.
///   Dummy      - layers behind the wall layer; they only complete the number density.
///   FloeWall   - the shell of a free rigid body (wall particle of the floe).
///   FloeInner  - the particles inside a free rigid body (complete the number density).
/// Systems rely on the order: `range(Fluid, Wall)` are the PPE's unknowns, `range(FloeWall,
/// FloeInner)` every particle of the floes.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace systems {

enum class ParticleKind : std::uint8_t { Fluid = 0, Wall = 1, Dummy = 2, FloeWall = 3, FloeInner = 4 };

inline constexpr std::size_t kParticleKindCount = 5;
inline constexpr std::array<std::string_view, kParticleKindCount> kParticleKindNames = {"fluid", "wall", "dummy", "floe_wall",
                                                                                         "floe_inner"};

constexpr std::string_view to_string(ParticleKind k) { return kParticleKindNames[static_cast<std::size_t>(k)]; }

/// The names, for SystemRegistry::set_particle_kinds and the store's layout.
inline std::vector<std::string> particle_kind_names() { return {kParticleKindNames.begin(), kParticleKindNames.end()}; }

}  // namespace systems
