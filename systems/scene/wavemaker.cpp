// SPDX-License-Identifier: MIT
#include "systems/scene/wavemaker.hpp"

#include "systems/scene/fluid_block.hpp"
#include "systems/scene/history_rows.hpp"
#include "systems/scene/lattice.hpp"
#include "systems/scene/tank.hpp"
#include "systems/waves/wave_theory.hpp"

#include <cmath>
#include <numbers>

namespace systems::scene {

using engine::Bounds;

double Wavemaker::omega() const { return 2.0 * std::numbers::pi / period; }
double Wavemaker::wavelength() const { return 2.0 * std::numbers::pi / wavenumber; }

double Wavemaker::displacement(double t) const {
  const double t_ramp = ramp_periods * period;
  const double ramp = t < t_ramp ? 0.5 * (1.0 - std::cos(std::numbers::pi * t / t_ramp)) : 1.0;
  return 0.5 * stroke * ramp * std::sin(omega() * t);
}

double Wavemaker::flap_angle(double t) const { return std::atan(displacement(t) / depth); }

double Wavemaker::flap_amplitude_deg() const { return std::atan(0.5 * stroke / depth) * 180.0 / std::numbers::pi; }

double Wavemaker::flap_angle_rate(double t) const {
  const double x = displacement(t);
  return depth * velocity(t) / (depth * depth + x * x);
}

double Wavemaker::velocity(double t) const {
  const double t_ramp = ramp_periods * period, w = omega();
  double ramp = 1.0, ramp_rate = 0.0;
  if (t < t_ramp) {
    ramp = 0.5 * (1.0 - std::cos(std::numbers::pi * t / t_ramp));
    ramp_rate = 0.5 * std::numbers::pi / t_ramp * std::sin(std::numbers::pi * t / t_ramp);
  }
  return 0.5 * stroke * (ramp_rate * std::sin(w * t) + ramp * w * std::cos(w * t));
}

namespace {

/// The tank whose interior holds the paddle's face (the only one named by `tank`, if given).
const Tank& paddle_tank(engine::ConfigTable& t, const engine::SceneDescription& d, double x) {
  const auto& all = tanks(d);
  if (all.empty()) t.fail("x", "a wavemaker stands in a [[tank]]; the scene has none");
  const std::string wanted = t.get_string("tank", "", "label of the tank it stands in (default: the one around x)");
  for (const auto& k : all)
    if (wanted.empty() ? (x > k.min.x() && x < k.max.x()) : k.label == wanted) return k;
  if (!wanted.empty()) t.fail("tank", fmt::format("no [[tank]] has label '{}'", wanted));
  t.fail("x", fmt::format("x = {} m lies in no tank's interior", x));
}

/// The paddle: `layers` particles thick behind its face, the tank's full height (and width);
/// refused when its back comes within one spacing of the end wall at full stroke. How far the
/// back travels: half the stroke for a piston; for a flap the turn at its top, which stands
/// above the still water.
void place_paddle(engine::ConfigTable& t, const Tank& tank, double bed_z, double l0, int dim, Wavemaker& w) {
  w.min = engine::Vec3(w.face_x - w.layers * l0, dim == 3 ? tank.min.y() : 0.0, tank.min.z());
  w.max = engine::Vec3(w.face_x, dim == 3 ? tank.max.y() : 0.0, tank.max.z());
  const double reach = w.flap() ? 0.5 * w.stroke * (w.max.z() - bed_z) / w.depth : 0.5 * w.stroke;
  const double back = w.min.x() - reach;
  if (back < tank.min.x() + l0)
    t.fail(w.driven() ? "stroke_history" : "x",
           fmt::format("the paddle's back reaches x = {:.4g} m at full stroke (S = {:.4g} m), within one spacing of the "
                       "tank's wall at x = {} m: put its face at x >= {:.4g} m",
                       back, w.stroke, tank.min.x(), tank.min.x() + l0 + w.layers * l0 + reach));
}

/// A paddle driven by its `stroke_history`: its stroke is twice the largest excursion (the
/// monotone cubic between the points never goes past them), and `floe check` says what drives it.
void read_signal_room(engine::ConfigTable& t, const Tank& tank, double bed_z, double l0, int dim, Wavemaker& w) {
  double peak = 0.0;
  for (std::size_t r = 0; r < w.signal_x.size(); ++r) {
    if (std::abs(w.signal_x[r]) >= tank.max.x() - tank.min.x())
      t.fail("stroke_history", fmt::format("row {}: X = {} m would take the paddle out of its tank (interior {:.4g} m long)", r,
                                           w.signal_x[r], tank.max.x() - tank.min.x()));
    peak = std::max(peak, std::abs(w.signal_x[r]));
  }
  w.stroke = 2.0 * peak;
  place_paddle(t, tank, bed_z, l0, dim, w);
  // A flap's excursion must leave the angle well inside the small turns the scene checks.
  if (w.flap() && peak > w.depth)
    t.fail("stroke_history", fmt::format("an excursion of {} m at the still water level turns the flap by more than 45 "
                                         "degrees (h = {:.4g} m)", peak, w.depth));
}

}  // namespace

void Wavemakers::read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) {
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing, g = -d.info.gravity.z();
  for (auto& t : root.tables("wavemaker", "paddles that make regular waves (linear wavemaker theory)")) {
    Wavemaker w;
    w.label = engine::checked_name(t, "label", t.get_string("label", fmt::format("paddle{}", makers.size()), "name of the paddle"));
    w.type = t.get_choice("type", "piston", {"piston", "flap"},
                          "paddle motion: a piston moves the whole depth alike; a flap turns about a hinge on the bed");
    w.face_x = t.require_real("x", {}, "x of the paddle's face at rest, water on its +x side [m]");
    const auto signal = t.get_rows("stroke_history", 2, "t, X",
                                   "the paddle's excursion X at points of time [s, m] (a piston's face; a flap's face at the "
                                   "still water level), a monotone cubic between them, at rest before the first and after "
                                   "the last; inline rows or a CSV file (a measured paddle signal, irregular waves), "
                                   "instead of height and period");
    if (!signal.empty()) {
      for (const char* regular : {"height", "period", "ramp_periods", "start_time"})
        if (t.has(regular))
          t.fail("stroke_history", fmt::format("comes with {}: give either the wave it should make (height, period, "
                                               "ramp_periods, start_time) or the paddle's signal", regular));
      w.signal_t = history_times(t, "stroke_history", signal);
      for (const auto& row : signal) w.signal_x.push_back(row[1]);
      if (w.signal_x.front() != 0.0)
        t.fail("stroke_history", fmt::format("row 0: X = {} m; the excursion starts at zero (the paddle starts at x)",
                                             w.signal_x.front()));
      w.start_time = w.signal_t.front();
    } else {
      w.height = t.require_real("height", Bounds::positive(), "target wave height H, trough to crest [m]");
      w.period = t.require_real("period", Bounds::positive(), "wave period T [s]");
      w.ramp_periods = t.get_real("ramp_periods", 3.0, Bounds::closed(0.5, 100.0),
                                  "periods over which the stroke grows from rest (a smooth start)");
      w.start_time = t.get_real("start_time", 0.0, Bounds::non_negative(),
                                "time the paddle starts [s] (after a quiet start: [system.\"mps/correction\"] settle_time)");
    }
    w.layers = static_cast<int>(t.get_int("layers", 3, Bounds::closed(3, 10), "particle layers of the paddle (3: wall, dummy, wall)"));
    w.material = t.get_string("material", "", "name of its [material.<name>] table (needed when floes touch it)");
    if (!(g > 0.0)) t.fail("type", "a wave needs gravity along -z (the scene's gravity has no downward z part)");

    const Tank& tank = paddle_tank(t, d, w.face_x);
    const double bed_z = tank.min.z();
    // The still water depth in front of the paddle: the top of the fluid blocks there.
    double top = -1e300;
    for (const auto& b : fluid_blocks(d)) {
      if (b.max.x() <= w.face_x || b.min.x() > w.face_x + l0) continue;  // not touching the face
      if (dim == 3 && (b.max.y() <= tank.min.y() || b.min.y() >= tank.max.y())) continue;
      top = std::max(top, b.max.z());
      if (b.min.x() < w.face_x - 0.5 * l0)
        t.fail("x", fmt::format("a [[fluid_block]] starts at x = {} m, behind the paddle's face (x = {} m): start it at "
                                "the face, the paddle pushes the water in front of it", b.min.x(), w.face_x));
    }
    if (top < -1e299)
      t.fail("x", fmt::format("no [[fluid_block]] starts at the paddle's face x = {} m (within one spacing): a wavemaker "
                              "needs water in front of it", w.face_x));
    w.depth = top - bed_z;
    if (!(w.depth > 2.0 * l0)) t.fail("x", fmt::format("the water in front of the paddle is {} m deep: fewer than two particles", w.depth));

    if (w.driven()) {
      read_signal_room(t, tank, bed_z, l0, dim, w);
      d.notes.push_back(fmt::format(
          "wavemaker '{}': {} driven by its stroke_history, {} points from {} s to {} s, excursion up to +-{:.4g} m{} in "
          "h = {:.4g} m (then at rest); the observers need the wave's `period` and `depth`, as no one period drives it",
          w.label, w.type, w.signal_t.size(), w.signal_t.front(), w.signal_t.back(), 0.5 * w.stroke,
          w.flap() ? fmt::format(" at the still water level (+-{:.3g} degrees)", w.flap_amplitude_deg()) : std::string(),
          w.depth));
      makers.push_back(w);
      continue;
    }
    w.wavenumber = waves::wavenumber(w.omega(), w.depth, g);
    const double kh = w.wavenumber * w.depth;
    const double steepness = w.height / w.wavelength(), limit = waves::breaking_steepness(kh);
    if (steepness > limit)
      t.fail("height", fmt::format("H = {} m is a breaking wave: H / lambda = {:.4f} exceeds the limit 0.142 tanh(kh) = {:.4f} "
                                   "(lambda = {:.4g} m, kh = {:.3f}); the highest regular wave at this period and depth is "
                                   "H = {:.4g} m", w.height, steepness, limit, w.wavelength(), kh, limit * w.wavelength()));
    const double height_per_stroke = w.flap() ? waves::flap_height_per_stroke(kh) : waves::piston_height_per_stroke(kh);
    w.stroke = w.height / height_per_stroke;

    place_paddle(t, tank, bed_z, l0, dim, w);
    if (tank.max.z() - top < w.height)
      t.fail("x", fmt::format("the tank's interior ends {:.4g} m above the still water, less than the wave height H = {} m: "
                              "the crests would overtop the paddle", tank.max.z() - top, w.height));
    d.notes.push_back(fmt::format(
        "wavemaker '{}': {}, H = {} m, T = {} s in h = {:.4g} m: lambda = {:.4g} m, kh = {:.3f}, H/lambda = {:.4f} "
        "(breaking at {:.4f}), stroke S = {:.4g} m{} (H/S = {:.4f}), from {} s with a ramp of {} periods; {:.3g} particles "
        "per H", w.label, w.type, w.height, w.period, w.depth, w.wavelength(), kh, steepness, limit, w.stroke,
        w.flap() ? fmt::format(" at the still water level, a turn of +-{:.3g} degrees about the hinge on the bed",
                               w.flap_amplitude_deg())
                 : std::string(),
        height_per_stroke, w.start_time, w.ramp_periods, w.height / l0));
    d.notes.push_back(fmt::format(
        "wavemaker '{}': the surface's orbit (a small floe's limit): heave H/2 = {:.4g} m, surge (H/2)/tanh(kh) = {:.4g} m; "
        "Stokes drift at the surface {:.4g} m/s; group speed {:.4g} m/s", w.label, 0.5 * w.height,
        waves::surface_orbit_surge(w.height, kh), waves::surface_stokes_drift(w.height, w.omega(), w.wavenumber, w.depth),
        0.5 * w.wavelength() / w.period * (1.0 + 2.0 * kh / std::sinh(2.0 * kh))));
    makers.push_back(w);
  }
}

double Wavemakers::particle_count(const engine::SceneInfo& scene) const {
  double count = 0.0;
  for (const auto& w : makers) count += box_cells(w.min, w.max, scene.spacing, scene.dimension);
  return count;
}

namespace {

/// Lays the paddle's particles and adds its body, moved by `table`: a piston's displacement
/// along x, or a flap's angle about its hinge on the bed at the face, turning about y (a
/// positive angle tips the top towards the water), its particles keeping their offsets from
/// the hinge so its lattice is known in its own frame.
void lay_paddle(engine::SceneLayout& layout, engine::ConfigTable& t, const Wavemaker& w, engine::Body& b,
                engine::MotionHistory table) {
  const int dim = layout.description.info.dimension;
  const double l0 = layout.description.info.spacing;
  b.com = 0.5 * (w.min + w.max);
  const std::size_t first = layout.solid.size();
  const auto n = lattice_counts(t, "x", w.max - w.min, l0, dim, w.layers);
  lay_solid_block(layout, w.min, n, l0, dim, Vec3::Zero(), w.body, fmt::format("wavemaker '{}'", w.label));
  if (w.flap()) {
    b.rotation = std::move(table);
    b.hinge = engine::Vec3(w.face_x, 0.0, w.min.z()), b.hinge_axis = engine::Vec3::UnitY();
    for (std::size_t k = first; k < layout.solid.size(); ++k) {
      auto& p = layout.solid[k];
      p.offset = p.r - b.hinge;
      const engine::Vec3 arm(p.offset.x(), 0.0, p.offset.z());  // distance from the hinge line
      b.hinge_reach = std::max(b.hinge_reach, arm.norm());
    }
  } else {
    b.history = std::move(table);
  }
  layout.add_body(std::move(b), fmt::format("wavemaker '{}'", w.label));
}

}  // namespace

void Wavemakers::build(engine::SceneLayout& layout) {
  auto tables = layout.root.tables("wavemaker", "");
  for (std::size_t wi = 0; wi < makers.size(); ++wi) {
    Wavemaker& w = makers[wi];
    w.body = static_cast<engine::Index>(layout.bodies.bodies.size());
    engine::Body b;
    b.label = w.label;
    b.material = w.material;
    b.motion = engine::BodyMotion::Prescribed;
    if (w.driven()) {
      // The signal's points as they are (a monotone cubic between them); a flap's as angles.
      std::vector<engine::Vec3> x;
      for (double excursion : w.signal_x)
        x.emplace_back(w.flap() ? std::atan(excursion / w.depth) : excursion, 0.0, 0.0);
      lay_paddle(layout, tables[wi], w, b, engine::MotionHistory::position_table(w.signal_t, std::move(x)));
      continue;
    }
    // The stroke as a Hermite table with its exact velocities, 128 points a period, over the
    // ramp and one period after it; that last period repeats for as long as the run goes on (a
    // resumed run may go past end_time). The cubic's error is at most (omega h)^4 / 384 =
    // 1.5e-8 of the amplitude (test_motion_history.cpp).
    constexpr int kPointsPerPeriod = 128;
    const auto ramp_points = static_cast<std::size_t>(std::ceil(w.ramp_periods * kPointsPerPeriod));
    const std::size_t points = ramp_points + kPointsPerPeriod + 1;
    const double dt_table = w.period / kPointsPerPeriod;
    // A piston's table is its displacement along x; a flap's is its angle about the hinge (in
    // the x component), theta = atan(X / h), X the excursion of its face at the still water level.
    std::vector<double> times(points);
    std::vector<engine::Vec3> x(points), v(points);
    for (std::size_t k = 0; k < points; ++k) {
      const double local = static_cast<double>(k) * dt_table;
      times[k] = w.start_time + local;
      x[k] = engine::Vec3(w.flap() ? w.flap_angle(local) : w.displacement(local), 0.0, 0.0);
      v[k] = engine::Vec3(w.flap() ? w.flap_angle_rate(local) : w.velocity(local), 0.0, 0.0);
    }
    x[0] = engine::Vec3::Zero();
    // The repeated period starts after the ramp (ramp_points >= the ramp's end): its two ends
    // are a whole period apart, where sin repeats; the last point is set to the first's value
    // exactly so the repetition joins without a step.
    x[points - 1] = x[points - 1 - kPointsPerPeriod], v[points - 1] = v[points - 1 - kPointsPerPeriod];
    auto table = engine::MotionHistory::position_table(std::move(times), std::move(x), std::move(v));
    table.repeat_last(w.period);
    lay_paddle(layout, tables[wi], w, b, std::move(table));
  }
}

const std::vector<Wavemaker>& wavemakers(const engine::SceneDescription& d) {
  static const std::vector<Wavemaker> none;
  const auto* p = d.find<Wavemakers>();
  return p ? p->makers : none;
}

}  // namespace systems::scene
