// SPDX-License-Identifier: MIT
#include "systems/observe/structure_load.hpp"

#include "engine/store/resources.hpp"
#include "systems/components/dem.hpp"
#include "systems/scene/structure.hpp"

#include <cmath>

namespace systems::observe {

StructureLoad::StructureLoad(engine::SystemArgs& a) {
  name_ = a.params.require_string("name", "");
  const auto& structures = scene::structures(a.description);
  if (structures.empty()) a.params.fail("type", "this observable needs a [[structure]] in the scene");
  const std::string label = a.params.get_string("structure", structures.front().label, "label of the structure (default: the first)");
  std::string known;
  bool found = false;
  for (std::size_t i = 0; i < structures.size(); ++i) {
    if (structures[i].label == label) structure_ = i, found = true;
    known += (i ? ", " : "") + structures[i].label;
  }
  if (!found) a.params.fail("structure", fmt::format("no structure is labelled '{}' (structures: {})", label, known));
  const std::string c = a.params.get_choice("component", "fx", {"fx", "fy", "fz", "mx", "my", "mz", "magnitude"},
                                            "fx, fy, fz: the force [N]; mx, my, mz: the moment about the structure's centre "
                                            "[N m]; magnitude: |F| [N] (2D: per metre of depth)");
  component_ = c == "magnitude" ? 6 : (c[0] == 'm' ? 3 : 0) + (c[1] - 'x');
  if (a.scene.dimension == 2 && (c == "fy" || c == "mx" || c == "mz"))
    a.params.fail("component", "a 2D scene has the force in x and z and the moment about y: fx, fz, my or magnitude");
  const std::string source = a.params.get_choice("source", "all", {"water", "floes", "all"},
                                                 "water: the fluid's pressure; floes: the floes' contacts; all: both");
  water_ = source != "floes", floes_ = source != "water";
  impulse_quantity_ = a.params.get_choice("quantity", "peak", {"peak", "impulse"},
                                          "peak: the value of largest magnitude over the window (with its sign); impulse: "
                                          "its integral over the window [N s]") == "impulse";
  t_start_ = a.params.get_real("t_start", 0.0, engine::Bounds::non_negative(), "start of the window [s]");
  t_end_ = a.params.get_real("t_end", a.description.end_time, engine::Bounds::non_negative(), "end of the window [s]");
  if (!(t_end_ > t_start_)) a.params.fail("t_end", fmt::format("must come after t_start = {} s", t_start_));
}

void StructureLoad::declare(engine::AccessList& a) const {
  a.read<engine::Clock>().read<StructureLoadRecord>().write<engine::Observables>();
}

void StructureLoad::run(engine::StepContext& ctx) {
  const auto& clock = ctx.clock();
  const auto& l = ctx.resource<StructureLoadRecord>().structures.at(structure_);
  // The impulse takes the floes' mean force over the step (impulse / dt); the peak their force
  // at the sub-step where it was largest.
  const Vec3 floes_f = impulse_quantity_ ? l.floes_force : l.floes_peak_force;
  const Vec3 floes_m = impulse_quantity_ ? l.floes_moment : l.floes_peak_moment;
  const Vec3 f = (water_ ? l.water_force : Vec3::Zero()) + (floes_ ? floes_f : Vec3::Zero());
  const Vec3 m = (water_ ? l.water_moment : Vec3::Zero()) + (floes_ ? floes_m : Vec3::Zero());
  const double value = component_ == 6 ? f.norm() : component_ < 3 ? f[component_] : m[component_ - 3];
  // The step [t, t + dt] counts when it ends in the window (the clock advances after the step).
  const double eps = 1e-9 * std::max(1.0, t_end_), end = clock.time + clock.dt;
  if (end > t_start_ + eps && end <= t_end_ + eps) {
    if (std::abs(value) > std::abs(peak_)) peak_ = value;
    impulse_ += value * clock.dt;
  }
  ctx.resource_mut<engine::Observables>().set(name_, impulse_quantity_ ? impulse_ : peak_);
}

}  // namespace systems::observe
