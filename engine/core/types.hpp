// SPDX-License-Identifier: MIT
#pragma once
/// @file Basic numeric types shared by the engine and the systems.
#include <Eigen/Core>
#include <cstdint>

namespace engine {

using Vec3 = Eigen::Vector3d;  ///< positions and vectors; 2D scenes keep y = 0 (x along, z up)
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;    ///< particle / body index; 2^31 particles is far beyond one node

}  // namespace engine
