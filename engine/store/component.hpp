// SPDX-License-Identifier: MIT
#pragma once
/// @file How a per-particle component is declared: once, with its name, value type and units.
///
/// @code
/// /// Pressure [Pa], solved by the PPE.
/// struct Pressure : engine::Component<double> {
///   static constexpr std::string_view kName = "pressure";
///   static constexpr std::string_view kUnits = "Pa";
///   static constexpr bool kOutput = true;   // written to the HDF5 snapshots
/// };
/// @endcode
/// The store creates the column the first time a system or the scene asks for it; sorting and
/// output handle every column automatically, so systems keep no private per-particle arrays.
#include <string_view>

namespace engine {

template <class T>
struct Component {
  using value_type = T;
  static constexpr bool kOutput = false;
};

/// A resource is non-particle data (neighbour list, cell grid, time step, bodies) that systems
/// read and write; it takes part in the access declarations just like a component.
/// A resource type needs `static constexpr std::string_view kName`.
template <class T>
concept ResourceType = requires { T::kName; };

template <class C>
concept ComponentType = requires {
  typename C::value_type;
  C::kName;
  C::kUnits;
};

}  // namespace engine
