// SPDX-License-Identifier: MIT
#pragma once
#include "engine/core/types.hpp"

#include <concepts>
#include <cstdint>
#include <type_traits>

namespace engine {

/// Particles of one kind occupy one contiguous index range of the store, the kinds in the order
/// of their numbers, so a system that works on one kind iterates `range(kind)` without a branch
/// per particle; reordering (sorting by cell) happens inside a kind's range only. What the kinds
/// are is not the engine's business: the systems name them (`SystemRegistry::set_particle_kinds`;
/// the built-in ones are systems/components/particle_kind.hpp) and use an enumeration over
/// std::uint8_t whose values are the kind numbers.
template <class K>
concept ParticleKindEnum = std::is_enum_v<K> && std::same_as<std::underlying_type_t<K>, std::uint8_t>;

/// The kind number of an enumerator.
template <ParticleKindEnum K>
constexpr std::size_t kind_number(K k) {
  return static_cast<std::size_t>(k);
}

}  // namespace engine
