// SPDX-License-Identifier: MIT
#pragma once
/// @file `[[wavemaker]]`: a piston or flap paddle that makes regular waves of a height H and
/// period T in water of depth h. The scene asks for the wave; the paddle's stroke follows from
/// linear wavemaker theory (Biesel's transfer functions, systems/waves/wave_theory.hpp; Dean &
/// Dalrymple 1991, section 6.2):
///   X(t) = (S / 2) r(t) sin(omega t),  S = H / (H/S)(kh),  omega = 2 pi / T,
/// k from omega^2 = g k tanh(kh), and r = (1 - cos(pi t' / t_ramp)) / 2 for t' < t_ramp (then 1),
/// a ramp that starts the paddle from rest with zero velocity and acceleration.
/// The paddle is a solid box (outer layer wall, inside dummy) spanning the tank's interior in
/// height (and width in 3D), its face towards the water at `x` when at rest, moved by
/// motion/prescribed as a prescribed body: a piston along x by X(t); a flap, hinged on the bed
/// at its face, turned about y by theta(t) = atan(X(t) / h), so that its face at the still water
/// level moves by X(t) and the motion falls linearly to nothing at the bed (S is then the
/// stroke at the still water level). `floe check` prints lambda, kh, H/lambda and the stroke.
/// Any other motion (a lab's measured paddle signal, irregular seas) is a `stroke_history`:
/// points (t, X) of the face's excursion, a monotone cubic between them.
#include "engine/scene/primitive.hpp"
#include "engine/scene/scene.hpp"

#include <string>
#include <vector>

namespace systems::scene {

struct Wavemaker {
  std::string label, type = "piston";
  double face_x = 0.0;      ///< the paddle's face at rest [m] (water on its +x side)
  double height = 0.0;      ///< target wave height H [m]
  double period = 0.0;      ///< T [s]
  double ramp_periods = 0.0;
  double start_time = 0.0;  ///< the paddle rests until then [s] (after a quiet start)
  double depth = 0.0;       ///< still water depth at the paddle [m], from the fluid blocks
  double wavenumber = 0.0;  ///< k [rad/m]
  double stroke = 0.0;      ///< S, peak to peak [m]
  int layers = 3;
  engine::Vec3 min, max;    ///< the paddle at rest [m]
  std::string material;
  engine::Index body = -1;
  double omega() const;
  double wavelength() const;
  /// The paddle's displacement along x at t' = t - start_time [m] and its velocity [m/s].
  double displacement(double t) const;
  double velocity(double t) const;
  bool flap() const { return type == "flap"; }
  /// Driven by a `stroke_history` (a measured or irregular signal) instead of a regular wave:
  /// then height, period and wavenumber are 0 and `stroke` is twice the largest excursion.
  bool driven() const { return !signal_t.empty(); }
  std::vector<double> signal_t, signal_x;  ///< the stroke_history's points [s], [m]
  /// A flap's angle about its hinge at t' [rad], theta = atan(X(t') / h) (its face at the still
  /// water level moves as a piston's would), and its rate [rad/s].
  double flap_angle(double t) const;
  double flap_angle_rate(double t) const;
  /// The largest turn of a flap, atan((S/2) / h), in degrees (what `floe check` prints).
  double flap_amplitude_deg() const;
};

class Wavemakers final : public engine::ScenePrimitive {
 public:
  static constexpr const char* kName = "wavemaker";
  void read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry& registry) override;
  double particle_count(const engine::SceneInfo& scene) const override;
  void build(engine::SceneLayout& layout) override;

  std::vector<Wavemaker> makers;
};

/// The scene's wavemakers (none when the registry has no such primitive).
const std::vector<Wavemaker>& wavemakers(const engine::SceneDescription& d);

}  // namespace systems::scene
