// SPDX-License-Identifier: MIT
#pragma once
/// @file The times of a prescribed-motion table read from a scene (a solid box's
/// `velocity_history` / `position_history`, a wavemaker's `stroke_history`): checked once here
/// so every table refuses the same mistakes with the same words.
#include "engine/scene/config.hpp"

#include <fmt/format.h>

#include <string>
#include <vector>

namespace systems::scene {

/// The first column of `rows`: at least two rows, t >= 0 in row 0, strictly increasing after.
inline std::vector<double> history_times(engine::ConfigTable& t, const std::string& key,
                                         const std::vector<std::vector<double>>& rows) {
  if (rows.size() < 2) t.fail(key, "needs at least two rows (points of time)");
  std::vector<double> times;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double time = rows[r][0];
    if (r == 0 && time < 0.0) t.fail(key, fmt::format("row 0: t = {} is before the start (t >= 0 accepted)", time));
    if (r > 0 && !(time > times.back()))
      t.fail(key, fmt::format("row {}: t = {} does not come after the row before (t = {}); times must increase", r, time,
                              times.back()));
    times.push_back(time);
  }
  return times;
}

}  // namespace systems::scene
