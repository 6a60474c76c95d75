// SPDX-License-Identifier: MIT
#pragma once
/// @file Per-body records: the solids of a scene (tank, gate, obstacles, floes).
/// Every particle of a solid carries the body's index in its `body` column. The engine only
/// stores the state; moving it is the job of systems (motion/prescribed, the DEM systems).
#include "engine/core/types.hpp"
#include "engine/store/motion_history.hpp"
#include "engine/store/state.hpp"

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace engine {

enum class BodyMotion { Fixed, Prescribed, Free };

/// One piece of a prescribed velocity history: velocity `v` for t in [t_begin, t_end).
struct VelocitySegment {
  double t_begin = 0.0, t_end = 0.0;
  Vec3 velocity = Vec3::Zero();
};

/// A force and torque (about the centre of mass) that one kind of interaction puts on a body,
/// as held over the last step [N, N m]. Which kinds there are is registered with the systems
/// (`SystemRegistry::add_body_load`: the fluid's pressure, the contacts, a method developer's
/// drag), not fixed here; the free-body integrator sums them all.
struct BodyLoad {
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
};

/// One registered kind of load: `name` (what systems look it up by), `column` (the prefix of
/// its three force columns in bodies.csv: "fh" -> fhx, fhy, fhz) and what computes it.
struct LoadChannel {
  std::string name, column, doc;
};

struct Body {
  std::string label;          ///< name in the scene (e.g. "gate", "tank", "B1")
  BodyMotion motion = BodyMotion::Fixed;
  std::vector<VelocitySegment> prescribed;  ///< for BodyMotion::Prescribed: constant pieces, or
  MotionHistory history;                    ///< a table of points (then `prescribed` is empty)
  /// A prescribed turn about a fixed hinge line (a flap paddle): `rotation` is a position table
  /// whose x component is the angle [rad] about `hinge_axis` (a unit vector) through `hinge`,
  /// from the body's placement; `hinge_reach` bounds its particles' distance from the line [m].
  /// A body that turns keeps its particles' rest-frame offsets from the hinge in the store's
  /// body_offset column, so its lattice (and its wall normals) can be found at any angle.
  MotionHistory rotation;
  Vec3 hinge = Vec3::Zero(), hinge_axis = Vec3::UnitY();
  double hinge_reach = 0.0;
  double mass = 0.0;          ///< [kg]; 0 for fixed and prescribed solids
  Mat3 inertia_body = Mat3::Zero();   ///< inertia tensor in the body frame about the CM [kg m^2]
  Vec3 com = Vec3::Zero();            ///< centre of mass [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity = Vec3::Zero();       ///< of the CM [m/s]
  Vec3 angular_velocity = Vec3::Zero();  ///< world frame [rad/s]
  Vec3 angular_momentum = Vec3::Zero();  ///< world frame, about the CM [kg m^2/s] (free bodies)
  std::string material;                  ///< name of a [material.<name>] table (free bodies)
  std::vector<BodyLoad> loads;           ///< one per BodyStore::channels entry
  std::vector<Index> particles;       ///< store indices (wall and dummy ranges are never sorted)

  /// True for a prescribed solid that turns about its hinge (then `history` is empty).
  bool turns() const { return !rotation.empty(); }
  /// The hinge angle at time t [rad].
  double hinge_angle(double t) const { return rotation.displacement(t).x(); }
  /// Where a point r goes when the body turns by `angle` [rad] about its hinge line.
  Vec3 turned(const Vec3& r, double angle) const { return hinge + Eigen::AngleAxisd(angle, hinge_axis) * (r - hinge); }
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
  /// speed at t (what the contact skin has always used for them); a turning body the fastest
  /// turn times its reach.
  double prescribed_speed_bound(double t, double window) const {
    if (turns()) return rotation.max_speed(t, t + window) * hinge_reach;  // |d theta/dt| r
    return history.empty() ? prescribed_velocity(t).norm() : history.max_speed(t, t + window);
  }
};

struct BodyStore {
  static constexpr std::string_view kName = "bodies";
  std::vector<Body> bodies;
  std::vector<LoadChannel> channels;  ///< the registered loads, in registration order
  /// Gives every body one load per channel (the engine, once the bodies are built).
  void set_channels(std::vector<LoadChannel> c) {
    channels = std::move(c);
    for (auto& b : bodies) b.loads.assign(channels.size(), BodyLoad{});
  }
  /// Index of the load channel `name` in every Body::loads; throws std::logic_error if no
  /// such load is registered (a system asking for one that register_builtin.cpp lacks).
  std::size_t channel(std::string_view name) const {
    for (std::size_t k = 0; k < channels.size(); ++k)
      if (channels[k].name == name) return k;
    throw std::logic_error("no body load '" + std::string(name) + "' is registered");
  }
  const BodyLoad& load(std::size_t body, std::string_view name) const { return bodies.at(body).loads.at(channel(name)); }
  /// Each body's particle list from the store's body column (body_of[i] = body of particle i,
  /// -1 for fluid): after a migration, or a rank's checkpoint, renumbered the store.
  void index_particles(std::span<const std::int32_t> body_of) {
    for (auto& b : bodies) b.particles.clear();
    for (std::size_t i = 0; i < body_of.size(); ++i)
      if (body_of[i] >= 0) bodies.at(static_cast<std::size_t>(body_of[i])).particles.push_back(static_cast<Index>(i));
  }
  bool any(BodyMotion m) const {
    for (const auto& b : bodies)
      if (b.motion == m) return true;
    return false;
  }
  /// The moving part of each body (the rest comes from the scene, which a checkpoint keeps).
  void save(StateSection& out) const {
    std::vector<std::string> labels;
    std::vector<Vec3> com, v, w, l;
    std::vector<Eigen::Quaterniond> q;
    for (const auto& b : bodies) {
      labels.push_back(b.label), com.push_back(b.com), q.push_back(b.orientation), v.push_back(b.velocity);
      w.push_back(b.angular_velocity), l.push_back(b.angular_momentum);
    }
    out.put_strings("labels", labels);
    out.put_vector("com", com), out.put_vector("orientation", q), out.put_vector("velocity", v);
    out.put_vector("angular_velocity", w), out.put_vector("angular_momentum", l);
    for (std::size_t k = 0; k < channels.size(); ++k) {  // force_hydro, torque_hydro, force_contact, ...
      std::vector<Vec3> f, t;
      for (const auto& b : bodies) f.push_back(b.loads[k].force), t.push_back(b.loads[k].torque);
      out.put_vector("force_" + channels[k].name, f), out.put_vector("torque_" + channels[k].name, t);
    }
  }
  void load(const StateSection& in) {
    const auto labels = in.get_strings("labels");
    if (labels.size() != bodies.size())
      throw CheckpointError("it holds " + std::to_string(labels.size()) + " bodies; the scene builds " + std::to_string(bodies.size()));
    for (std::size_t b = 0; b < bodies.size(); ++b)
      if (labels[b] != bodies[b].label)
        throw CheckpointError("its body " + std::to_string(b) + " is '" + labels[b] + "'; the scene's is '" + bodies[b].label + "'");
    std::vector<Vec3> com, v, w, l;
    std::vector<Eigen::Quaterniond> q;
    in.get_vector("com", com), in.get_vector("orientation", q), in.get_vector("velocity", v);
    in.get_vector("angular_velocity", w), in.get_vector("angular_momentum", l);
    std::vector<std::vector<Vec3>> f(channels.size()), t(channels.size());
    for (std::size_t k = 0; k < channels.size(); ++k)
      in.get_vector("force_" + channels[k].name, f[k]), in.get_vector("torque_" + channels[k].name, t[k]);
    for (const auto* x : {&com, &v, &w, &l})
      if (x->size() != bodies.size()) throw CheckpointError("its body state has the wrong length (damaged)");
    for (std::size_t k = 0; k < channels.size(); ++k)
      if (f[k].size() != bodies.size() || t[k].size() != bodies.size())
        throw CheckpointError("its body loads have the wrong length (damaged)");
    if (q.size() != bodies.size()) throw CheckpointError("its body orientations have the wrong length (damaged)");
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      auto& x = bodies[b];
      x.com = com[b], x.orientation = q[b], x.velocity = v[b], x.angular_velocity = w[b], x.angular_momentum = l[b];
      for (std::size_t k = 0; k < channels.size(); ++k) x.loads[k] = {f[k][b], t[k][b]};
    }
  }
};

}  // namespace engine
