// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"

#include <vector>

namespace systems::observe {

/// Free-surface profile seen from the front at given times: z of the water surface along x
/// (paper Figs. 7 and 17), written to DIR/profile_<t>.csv (columns x,z; t with two decimals,
/// e.g. profile_0.41.csv). Fluid is projected on the x–z plane (all y) and binned in columns
/// one spacing wide; in each column the surface is the top of the water connected to the bed:
/// walking up from the bed, a vertical gap wider than `max_gap` l0 (default 4) ends the column,
/// so splash above the water does not count; a floe's particles fill the column like water
/// (the water under and on a floe is one column). Only fluid particles with at least
/// `min_neighbours` (default 4) fluid neighbours count: drops and thin spray are splash too.
/// A column without water reads the bed height. A cavity under a breaking front taller than
/// the gap also ends the column: the profile then reads the water below it.
class SurfaceProfile final : public engine::SystemBase<SurfaceProfile> {
 public:
  static constexpr std::string_view kName = "observe/surface_profile";
  static constexpr engine::Phase kPhase = engine::Phase::Observe;
  explicit SurfaceProfile(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void run(engine::StepContext& ctx) override;
  /// Each rank lists the particles it owns; the lists are gathered, every rank builds the table.
  bool runs_on_ranks() const override { return true; }

  // Running state across output times, for checkpoints.
  void save(engine::StateSection& out) const override { out.put("next", next_); }
  void load(const engine::StateSection& in) override {
    next_ = in.get<std::size_t>("next");
  }
 private:
  std::vector<double> times_;
  std::size_t next_ = 0;  ///< first time not yet written
  double x_min_ = 0.0, x_max_ = 0.0, bed_z_ = 0.0, max_gap_ = 0.0, l0_ = 0.0;
  int ranks_ = 1;
  long min_neighbours_{};
};

}  // namespace systems::observe
