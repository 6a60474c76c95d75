// SPDX-License-Identifier: MIT
#include "systems/observe/floe_motion.hpp"

#include "engine/store/body_store.hpp"
#include "systems/observe/body_lookup.hpp"

#include <cmath>

namespace systems::observe {

FloeMotion::FloeMotion(engine::SystemArgs& a)
    : name_(a.params.require_string("name", "")), window_(ObservationWindow::read(a)), wave_(TargetWave::read(a, false)) {
  const std::string q = a.params.get_choice("quantity", "heave_amplitude",
                                            {"heave_amplitude", "surge_amplitude", "pitch_amplitude", "drift_velocity"},
                                            "what of the floe's motion: amplitudes at the wave's frequency, or the mean drift");
  quantity_ = q == "heave_amplitude" ? Quantity::Heave
              : q == "surge_amplitude" ? Quantity::Surge
              : q == "pitch_amplitude" ? Quantity::Pitch
                                       : Quantity::Drift;
  body_ = engine::as_size(floe_body_index(a, "floe"));
  if (window_.end - window_.start < wave_.period)
    a.params.fail("t_end", fmt::format("the window holds less than one wave period ({} s)", wave_.period));
}

void FloeMotion::declare(engine::AccessList& a) const {
  a.read<engine::BodyStore>().read<engine::Clock>().write<engine::Observables>();
}

void FloeMotion::run(engine::StepContext& ctx) {
  const double t = ctx.clock().time;
  const auto& b = ctx.resource<engine::BodyStore>().bodies[body_];
  if (window_.contains(t)) {
    double v = 0.0;
    switch (quantity_) {
      case Quantity::Heave: v = b.com.z(); break;
      case Quantity::Surge:
      case Quantity::Drift: v = b.com.x(); break;
      case Quantity::Pitch: {
        // The angle of the body's x axis in the x-z plane: a rotation theta about y takes x to
        // (cos theta, 0, -sin theta).
        const engine::Vec3 ex = b.orientation.toRotationMatrix().col(0);
        v = std::atan2(-ex.z(), ex.x());
        break;
      }
    }
    record_.add(t, v);
  }
  double value = 0.0;
  if (quantity_ == Quantity::Drift) value = trend_slope(record_, wave_.omega());
  else value = std::abs(harmonic(record_, wave_.omega(), true));
  ctx.resource_mut<engine::Observables>().set(name_, value);
}

}  // namespace systems::observe
