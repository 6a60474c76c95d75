// SPDX-License-Identifier: MIT
#include "systems/observe/reflection.hpp"

namespace systems::observe {

Reflection::Reflection(engine::SystemArgs& a)
    : name_(a.params.require_string("name", "")), gauge1_(GaugeLine::read(a, "x1")), gauge2_(GaugeLine::read(a, "x2")),
      window_(ObservationWindow::read(a)), wave_(TargetWave::read(a, true)), ranks_(a.scene.ranks) {
  const double lambda = 2.0 * std::numbers::pi / wave_.k;
  const double spacing = std::abs(gauge2_.x - gauge1_.x) / lambda;
  const double folded = spacing - std::floor(2.0 * spacing) / 2.0;  // the method repeats every half wavelength
  if (folded < 0.05 || folded > 0.45)
    a.params.fail("x2", fmt::format("the gauges are {:.3f} wavelengths apart (lambda = {:.4g} m): the two-gauge method needs "
                                    "0.05 to 0.45 wavelengths (modulo a half) between them, e.g. x2 = x1 + {:.4g} m",
                                    spacing, lambda, 0.25 * lambda));
  if (window_.end - window_.start < wave_.period)
    a.params.fail("t_end", fmt::format("the window holds less than one wave period ({} s)", wave_.period));
}

void Reflection::declare(engine::AccessList& a) const {
  a.read<engine::Position>().read<Interactions>().read<engine::Clock>().write<engine::Observables>();
  engine::declare_communication(a, ranks_);
}

void Reflection::run(engine::StepContext& ctx) {
  const double t = ctx.clock().time;
  const double level1 = gauge1_.level(ctx), level2 = gauge2_.level(ctx);
  if (window_.contains(t)) first_.add(t, level1), second_.add(t, level2);
  const auto ir = separate_incident_reflected(harmonic(first_, wave_.omega()), harmonic(second_, wave_.omega()), wave_.k,
                                              gauge1_.x, gauge2_.x);
  auto& obs = ctx.resource_mut<engine::Observables>();
  obs.set(name_, ir.incident > 0.0 ? ir.reflected / ir.incident : 0.0);
  obs.set(name_ + "_Hi_m", 2.0 * ir.incident);
  obs.set(name_ + "_Hr_m", 2.0 * ir.reflected);
}

}  // namespace systems::observe
