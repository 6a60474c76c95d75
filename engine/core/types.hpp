// SPDX-License-Identifier: MIT
#pragma once
/// @file Basic numeric types shared by the engine and the systems.
#include <Eigen/Core>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace engine {

using Vec3 = Eigen::Vector3d;  ///< positions and vectors; 2D scenes keep y = 0 (x along, z up)
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;    ///< particle / body index; 2^31 particles is far beyond one node

/// An index or count as a container subscript: `pos[as_size(i)]` for an Index i (the columns
/// are std::vector, the particle numbers int32 to halve the neighbour lists).
template <std::integral T>
constexpr std::size_t as_size(T i) noexcept {
  return static_cast<std::size_t>(i);
}
/// An enumerator as a subscript of a table with one entry per enumerator (ParticleKind).
template <class E>
  requires std::is_enum_v<E>
constexpr std::size_t as_size(E e) noexcept {
  return static_cast<std::size_t>(e);
}

}  // namespace engine
