// SPDX-License-Identifier: MIT
#pragma once
#include "systems/observe/gauge.hpp"

namespace systems::observe {

/// Mean wave period at a gauge [s]: the zero-up-crossing period (time between the first and the
/// last up-crossing of the level about its mean, over the number of waves between them) inside
/// the window, from the gauge's level sampled at the output times (the output step bounds its
/// resolution: each crossing is interpolated linearly between two samples). 0 until the
/// window holds one complete wave.
class WavePeriod final : public GaugeRecordObserver<WavePeriod> {
 public:
  static constexpr std::string_view kName = "observe/wave_period";
  explicit WavePeriod(engine::SystemArgs& a) : GaugeRecordObserver(a) {}
  double report(const WaveRecord& record) const { return up_crossing(record).period; }
};

}  // namespace systems::observe
