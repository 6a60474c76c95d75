// SPDX-License-Identifier: MIT
#pragma once
#include "systems/observe/gauge.hpp"

namespace systems::observe {

/// Mean wave height at a gauge [m]: the zero-up-crossing height (crest minus trough of each
/// complete wave, about the record's mean level) averaged over the waves inside the window, from
/// the water level (observe/water_level's gauge) sampled at the output times. 0 until the
/// window holds one complete wave. Compare with the wavemaker's target H (docs/waves.md).
class WaveHeight final : public GaugeRecordObserver<WaveHeight> {
 public:
  static constexpr std::string_view kName = "observe/wave_height";
  explicit WaveHeight(engine::SystemArgs& a) : GaugeRecordObserver(a) {}
  double report(const WaveRecord& record) const { return up_crossing(record).height; }
};

}  // namespace systems::observe
