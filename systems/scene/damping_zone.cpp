// SPDX-License-Identifier: MIT
#include "systems/scene/damping_zone.hpp"

#include "systems/scene/fluid_block.hpp"

#include <algorithm>

namespace systems::scene {

void DampingZones::read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) {
  for (auto& t : root.tables("damping_zone", "slabs across x where the water's velocity is relaxed to rest (absorbing beach)")) {
    DampingZone z;
    z.x_start = t.require_real("x_start", {}, "x where the damping begins, at zero strength [m]");
    z.x_end = t.require_real("x_end", {}, "x where it reaches full strength (and keeps it beyond) [m]; x_end < x_start "
                                          "damps towards -x");
    if (z.x_end == z.x_start) t.fail("x_end", "must differ from x_start: the damping grows over the zone's length");
    z.strength = t.get_real("strength", 10.0, engine::Bounds::positive(),
                            "full relaxation rate sigma_max [1/s]: du/dt = -sigma(x) u, sigma = sigma_max s^2");
    const double lo = std::min(z.x_start, z.x_end), hi = std::max(z.x_start, z.x_end);
    bool wet = false;
    for (const auto& b : fluid_blocks(d))
      wet = wet || (z.x_end > z.x_start ? b.max.x() > lo : b.min.x() < hi);
    if (!wet)
      t.fail("x_start", fmt::format("no [[fluid_block]] reaches the zone ({} to {} m): a damping zone without water damps nothing",
                                    z.x_start, z.x_end));
    d.notes.push_back(fmt::format("damping zone: x = {} to {} m (then beyond), sigma_max = {} 1/s, sigma ~ s^2", z.x_start,
                                  z.x_end, z.strength));
    zones.push_back(z);
  }
}

const std::vector<DampingZone>& damping_zones(const engine::SceneDescription& d) {
  static const std::vector<DampingZone> none;
  const auto* p = d.find<DampingZones>();
  return p ? p->zones : none;
}

}  // namespace systems::scene
