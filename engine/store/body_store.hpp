// SPDX-License-Identifier: MIT
#pragma once
/// @file Per-body records: the solids of a scene (tank, gate, obstacles, floes).
/// Every particle of a solid carries the body's index in its `body` column. The engine only
/// stores the state; moving it is the job of systems (motion/prescribed, the DEM systems).
#include "engine/core/types.hpp"

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace engine {

enum class BodyMotion { Fixed, Prescribed, Free };

/// One piece of a prescribed velocity history: velocity `v` for t in [t_begin, t_end).
struct VelocitySegment {
  double t_begin = 0.0, t_end = 0.0;
  Vec3 velocity = Vec3::Zero();
};

struct Body {
  std::string label;          ///< name in the scene (e.g. "gate", "tank", "B1")
  BodyMotion motion = BodyMotion::Fixed;
  std::vector<VelocitySegment> prescribed;  ///< for BodyMotion::Prescribed
  double mass = 0.0;          ///< [kg]; 0 for fixed and prescribed solids
  Mat3 inertia_body = Mat3::Zero();   ///< inertia tensor in the body frame about the CM [kg m^2]
  Vec3 com = Vec3::Zero();            ///< centre of mass [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity = Vec3::Zero();       ///< of the CM [m/s]
  Vec3 angular_velocity = Vec3::Zero();  ///< world frame [rad/s]
  Vec3 angular_momentum = Vec3::Zero();  ///< world frame, about the CM [kg m^2/s] (free bodies)
  std::string material;                  ///< name of a [material.<name>] table (free bodies)
  Vec3 force_hydro = Vec3::Zero(), torque_hydro = Vec3::Zero();
  Vec3 force_contact = Vec3::Zero(), torque_contact = Vec3::Zero();
  std::vector<Index> particles;       ///< store indices (wall and dummy ranges are never sorted)

  /// Inertia tensor in the world frame, R I_body R^T.
  Mat3 inertia_world() const {
    const Mat3 r = orientation.toRotationMatrix();
    return r * inertia_body * r.transpose();
  }
  /// Prescribed velocity at time t (zero outside every segment).
  Vec3 prescribed_velocity(double t) const {
    for (const auto& s : prescribed)
      if (t >= s.t_begin && t < s.t_end) return s.velocity;
    return Vec3::Zero();
  }
};

struct BodyStore {
  static constexpr std::string_view kName = "bodies";
  std::vector<Body> bodies;
  bool any(BodyMotion m) const {
    for (const auto& b : bodies)
      if (b.motion == m) return true;
    return false;
  }
};

}  // namespace engine
