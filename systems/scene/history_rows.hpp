// SPDX-License-Identifier: MIT
#pragma once
/// @file The times of a prescribed-motion table read from a scene (a solid box's
/// `velocity_history` / `position_history`, a wavemaker's `stroke_history`): checked once here
/// so every table refuses the same mistakes with the same words.
#include "engine/scene/config.hpp"
#include "engine/store/motion_history.hpp"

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

/// `velocity_history` or `position_history` of a prescribed solid (a [[solid_box]], a
/// [[structure]]): rows [t, components of dim], inline or from a CSV file, times strictly
/// increasing from t >= 0; a position history starts at zero displacement (`start` says where
/// the solid starts, for the message). Empty when neither key is given.
inline engine::MotionHistory read_solid_history(engine::ConfigTable& t, int dim, const std::string& start) {
  const std::string comps = dim == 2 ? "xz" : "xyz";
  const auto header = [&](const char* prefix) {
    std::string h = "t";
    for (char c : comps) h += fmt::format(", {}{}", prefix, c);
    return h;
  };
  const std::size_t columns = 1 + static_cast<std::size_t>(dim);
  const auto v_rows = t.get_rows("velocity_history", columns, header("v"),
                                 "prescribed velocity at points of time [s, m/s], linear between them, at rest "
                                 "outside them; inline rows or a CSV file (instead of velocity)");
  const auto x_rows = t.get_rows("position_history", columns, header("d"),
                                 "displacement from the solid's placement at points of time [s, m], a monotone cubic "
                                 "between them, at rest outside them; inline rows or a CSV file");
  if (v_rows.empty() && x_rows.empty()) return {};
  const char* key = v_rows.empty() ? "position_history" : "velocity_history";
  if (!v_rows.empty() && !x_rows.empty()) t.fail("position_history", "give one of velocity_history and position_history");
  const auto& rows = v_rows.empty() ? x_rows : v_rows;
  std::vector<double> times = history_times(t, key, rows);
  std::vector<engine::Vec3> values;
  for (const auto& row : rows)
    values.push_back(dim == 2 ? engine::Vec3(row[1], 0.0, row[2]) : engine::Vec3(row[1], row[2], row[3]));
  if (!x_rows.empty() && values.front().squaredNorm() > 0.0)
    t.fail(key, fmt::format("row 0: the displacement must be zero ({})", start));
  return v_rows.empty() ? engine::MotionHistory::position_table(std::move(times), std::move(values))
                        : engine::MotionHistory::velocity_table(std::move(times), std::move(values));
}

}  // namespace systems::scene
