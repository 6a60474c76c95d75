// SPDX-License-Identifier: MIT
#pragma once
/// @file Per-body records: the solids of a scene (tank, gate, obstacles, floes).
/// Every particle of a solid carries the body's index in its `body` column. The engine only
/// stores the state; moving it is the job of systems (motion/prescribed, the DEM systems).
#include "engine/core/types.hpp"
#include "engine/store/motion_history.hpp"
#include "engine/store/state.hpp"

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
  std::vector<VelocitySegment> prescribed;  ///< for BodyMotion::Prescribed: constant pieces, or
  MotionHistory history;                    ///< a table of points (then `prescribed` is empty)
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
  /// Prescribed velocity at time t (zero outside every segment and outside the table).
  Vec3 prescribed_velocity(double t) const {
    if (!history.empty()) return history.velocity(t);
    for (const auto& s : prescribed)
      if (t >= s.t_begin && t < s.t_end) return s.velocity;
    return Vec3::Zero();
  }
  /// The velocity a step [t, t + dt] moves the body with: a constant piece's velocity is held
  /// over the step in which t falls (so the step in which a piece ends moves a whole dt); a
  /// table gives the mean velocity over the step, its displacement integrated exactly.
  Vec3 prescribed_step_velocity(double t, double dt) const {
    return history.empty() ? prescribed_velocity(t) : history.mean_velocity(t, dt);
  }
  /// A bound of the prescribed speed over [t, t + window] [m/s]; constant pieces give the
  /// speed at t (what the contact skin has always used for them).
  double prescribed_speed_bound(double t, double window) const {
    return history.empty() ? prescribed_velocity(t).norm() : history.max_speed(t, t + window);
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
  /// The moving part of each body (the rest comes from the scene, which a checkpoint keeps).
  void save(StateSection& out) const {
    std::vector<std::string> labels;
    std::vector<Vec3> com, v, w, l, fh, th, fc, tc;
    std::vector<Eigen::Quaterniond> q;
    for (const auto& b : bodies) {
      labels.push_back(b.label), com.push_back(b.com), q.push_back(b.orientation), v.push_back(b.velocity);
      w.push_back(b.angular_velocity), l.push_back(b.angular_momentum);
      fh.push_back(b.force_hydro), th.push_back(b.torque_hydro), fc.push_back(b.force_contact), tc.push_back(b.torque_contact);
    }
    out.put_strings("labels", labels);
    out.put_vector("com", com), out.put_vector("orientation", q), out.put_vector("velocity", v);
    out.put_vector("angular_velocity", w), out.put_vector("angular_momentum", l);
    out.put_vector("force_hydro", fh), out.put_vector("torque_hydro", th);
    out.put_vector("force_contact", fc), out.put_vector("torque_contact", tc);
  }
  void load(const StateSection& in) {
    const auto labels = in.get_strings("labels");
    if (labels.size() != bodies.size())
      throw CheckpointError("it holds " + std::to_string(labels.size()) + " bodies; the scene builds " + std::to_string(bodies.size()));
    for (std::size_t b = 0; b < bodies.size(); ++b)
      if (labels[b] != bodies[b].label)
        throw CheckpointError("its body " + std::to_string(b) + " is '" + labels[b] + "'; the scene's is '" + bodies[b].label + "'");
    std::vector<Vec3> com, v, w, l, fh, th, fc, tc;
    std::vector<Eigen::Quaterniond> q;
    in.get_vector("com", com), in.get_vector("orientation", q), in.get_vector("velocity", v);
    in.get_vector("angular_velocity", w), in.get_vector("angular_momentum", l);
    in.get_vector("force_hydro", fh), in.get_vector("torque_hydro", th);
    in.get_vector("force_contact", fc), in.get_vector("torque_contact", tc);
    for (const auto* x : {&com, &v, &w, &l, &fh, &th, &fc, &tc})
      if (x->size() != bodies.size()) throw CheckpointError("its body state has the wrong length (damaged)");
    if (q.size() != bodies.size()) throw CheckpointError("its body orientations have the wrong length (damaged)");
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      auto& x = bodies[b];
      x.com = com[b], x.orientation = q[b], x.velocity = v[b], x.angular_velocity = w[b], x.angular_momentum = l[b];
      x.force_hydro = fh[b], x.torque_hydro = th[b], x.force_contact = fc[b], x.torque_contact = tc[b];
    }
  }
};

}  // namespace engine
