// SPDX-License-Identifier: MIT
#include "engine/scene/scene.hpp"

#include "engine/store/core_components.hpp"
#include "engine/system/registry.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include <sys/resource.h>
#include <unistd.h>

namespace engine {

namespace {

constexpr double kOverlapFraction = 0.99;  // closer than 0.99 l0 counts as overlapping

long lattice_count(ConfigTable& t, const char* key, double extent, double l0) {
  const long n = std::lround(extent / l0);
  if (n < 1)
    t.fail(key, fmt::format("extent {:.4g} m is smaller than one particle spacing ({:.4g} m)", extent, l0));
  return n;
}

/// Particles per axis of a box of edge lengths `extent` (1 along y in 2D), at least `at_least`.
std::array<long, 3> lattice_counts(ConfigTable& t, const char* key, const Vec3& extent, double l0, int dim,
                                   long at_least = 1) {
  std::array<long, 3> n{1, 1, 1};
  for (int a = 0; a < 3; ++a)
    if (!(dim == 2 && a == 1)) n[as_size(a)] = std::max(lattice_count(t, key, extent[a], l0), at_least);
  return n;
}

/// The lattice point (i, j, m) of a box whose lower corner is `lo`: lo + (index + 1/2) l0.
Vec3 lattice_point(const Vec3& lo, long i, long j, long m, double l0, int dim) {
  return {lo.x() + (static_cast<double>(i) + 0.5) * l0, dim == 2 ? 0.0 : lo.y() + (static_cast<double>(j) + 0.5) * l0,
          lo.z() + (static_cast<double>(m) + 0.5) * l0};
}

/// True for the outermost layer of an n[0] x n[1] x n[2] lattice (y ignored in 2D).
bool on_lattice_surface(long i, long j, long m, const std::array<long, 3>& n, int dim) {
  return i == 0 || i == n[0] - 1 || m == 0 || m == n[2] - 1 || (dim == 3 && (j == 0 || j == n[1] - 1));
}

void check_box(ConfigTable& t, const Vec3& lo, const Vec3& hi, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (!(hi[a] > lo[a])) t.fail("max", fmt::format("must be greater than min in every coordinate (axis {})", "xyz"[a]));
  }
}

bool boxes_overlap(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (a1[a] <= b0[a] || b1[a] <= a0[a]) return false;
  }
  return true;
}

struct Point {
  Vec3 r;
  Vec3 u;
  ParticleKind kind;
  Index body;
  Vec3 offset = Vec3::Zero();  // in the body frame (free bodies)
};

}  // namespace

bool SceneDescription::has_moving_solids() const {
  for (const auto& s : solid_boxes)
    if (s.velocity.squaredNorm() > 0.0 || !s.history.empty()) return true;
  return false;
}

namespace {
/// `velocity_history` or `position_history` of a [[solid_box]]: rows [t, components of dim],
/// inline or from a CSV file, times strictly increasing from t >= 0; a position history starts
/// at zero displacement (the box starts where min and max put it).
void read_motion_history(ConfigTable& t, SolidBox& s, int dim) {
  const std::string comps = dim == 2 ? "x, z" : "x, y, z";
  const auto header = [&](const char* prefix) {
    std::string h = "t";
    for (char c : comps)
      if (c != ',' && c != ' ') h += fmt::format(", {}{}", prefix, c);
    return h;
  };
  const std::size_t columns = 1 + as_size(dim);
  const auto v_rows = t.get_rows("velocity_history", columns, header("v"),
                                 "prescribed velocity at points of time [s, m/s], linear between them, at rest "
                                 "outside them; inline rows or a CSV file (instead of velocity)");
  const auto x_rows = t.get_rows("position_history", columns, header("d"),
                                 "displacement from where min/max put the box at points of time [s, m], a "
                                 "monotone cubic between them, at rest outside them; inline rows or a CSV file");
  if (v_rows.empty() && x_rows.empty()) return;
  const char* key = v_rows.empty() ? "position_history" : "velocity_history";
  if (!v_rows.empty() && !x_rows.empty()) t.fail("position_history", "give one of velocity_history and position_history");
  for (const char* legacy : {"velocity", "motion_start", "motion_end"})
    if (t.has(legacy))
      t.fail(key, fmt::format("comes with {}: give either velocity (with motion_start, motion_end) or a history", legacy));
  const auto& rows = v_rows.empty() ? x_rows : v_rows;
  if (rows.size() < 2) t.fail(key, "needs at least two rows (points of time)");
  std::vector<double> times;
  std::vector<Vec3> values;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    if (r == 0 && row[0] < 0.0) t.fail(key, fmt::format("row 0: t = {} is before the start (t >= 0 accepted)", row[0]));
    if (r > 0 && !(row[0] > times.back()))
      t.fail(key, fmt::format("row {}: t = {} does not come after the row before (t = {}); times must increase", r, row[0],
                              times.back()));
    times.push_back(row[0]);
    values.push_back(dim == 2 ? Vec3(row[1], 0.0, row[2]) : Vec3(row[1], row[2], row[3]));
  }
  if (!x_rows.empty() && values.front().squaredNorm() > 0.0)
    t.fail(key, "row 0: the displacement must be zero (the box starts where min and max put it; move them instead)");
  s.history = v_rows.empty() ? MotionHistory::position_table(std::move(times), std::move(values))
                             : MotionHistory::velocity_table(std::move(times), std::move(values));
}
}  // namespace

namespace {
/// Names end up as CSV headers and cells (observables.csv, bodies.csv): refuse the characters
/// that would break a row, and the empty name.
const std::string& checked_name(ConfigTable& t, std::string_view key, const std::string& name) {
  if (name.empty()) t.fail(key, "must not be empty");
  for (const char c : name)
    if (c == ',' || c == '"' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      t.fail(key, fmt::format("'{}' has a character a CSV header cannot hold (a comma, a quote or a control character); "
                              "use letters, digits, '_', '-' or '.'",
                              name));
  return name;
}

/// Refuses, before any lattice is walked or allocated, a scene whose particle count would not fit
/// in this machine's memory (a spacing typed a few orders too small): about 1.6 kB a particle was
/// measured on the paper's case at 2 mm (peak resident memory over particles); 2 kB is taken.
/// Memory this process may use: the physical memory, lowered by an address-space limit
/// (ulimit -v) or a cgroup v2 limit (a batch job's allocation) when one is set. 0: unknown.
double usable_memory_bytes() {
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES)), page = static_cast<double>(sysconf(_SC_PAGE_SIZE));
  double memory = pages > 0 && page > 0 ? pages * page : 0.0;
  auto lower = [&](double limit) {
    if (limit > 0 && (memory <= 0 || limit < memory)) memory = limit;
  };
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) lower(static_cast<double>(as.rlim_cur));
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  std::string word;
  if (cgroup >> word && word != "max") {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end && *end == '\0') lower(v);
  }
  return memory;
}

/// The particle count from the lattice counts alone, and the memory it needs, before anything
/// is allocated: a spacing that would exhaust the machine is refused here (unless --force),
/// not met as std::bad_alloc minutes into the build.
void check_particle_estimate(SceneDescription& d, ConfigTable& root) {
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  auto cells = [&](const Vec3& lo, const Vec3& hi) {
    double n = 1.0;
    for (int a = 0; a < 3; ++a)
      if (!(dim == 2 && a == 1)) n *= std::max(1.0, std::round((hi[a] - lo[a]) / l0));
    return n;
  };
  double count = 0.0;
  for (const auto& f : d.fluid_blocks) count += cells(f.min, f.max);
  for (const auto& k : d.tanks) {
    const double layers = static_cast<double>(k.wall_layers + k.dummy_layers) * l0;
    const Vec3 pad = Vec3::Constant(layers);
    Vec3 top = k.max + pad;
    if (k.open_top) top.z() = k.max.z();  // no lid: the walls end at the interior's top
    const double outer = cells(k.min - pad, top);
    count += std::isfinite(outer) ? outer - cells(k.min, k.max) : outer;
  }
  for (const auto& b : d.solid_boxes) count += cells(b.min, b.max);
  for (const auto& f : d.floes) count += f.shape->particle_count(l0, dim);
  const double bytes_each = SceneDescription::kEstimatedBytesPerParticle;
  const double limit = root.scene().memory_limit();
  const double memory = limit > 0 ? limit : usable_memory_bytes();
  d.estimate = {count, count * bytes_each, memory};
  // Particles are numbered with 32 bits (engine/core/types.hpp): beyond that no --force helps.
  constexpr double kMostParticles = 2147483647.0;
  if (!(count < kMostParticles))
    root.fail("spacing", fmt::format("l0 = {} m gives about {:.3g} particles; accepted: fewer than 2^31 (floe numbers particles "
                                     "with 32 bits); use a larger spacing", l0, count));
  if (memory > 0 && count * bytes_each > memory && !root.scene().force())
    root.fail("spacing", fmt::format("l0 = {} m gives about {:.3g} particles, needing ~{:.3g} GB (~{:.0f} bytes each), more than "
                                     "the {:.3g} GB this process may use; use a larger spacing (or --force to try anyway)",
                                     l0, count, count * bytes_each / 1e9, bytes_each, memory / 1e9));
}
}  // namespace

SceneDescription read_scene(std::shared_ptr<SceneConfig> cfg, ConfigTable& root, const SystemRegistry& registry) {
  SceneDescription d;
  d.config = cfg;
  auto& info = d.info;
  info.file = cfg->file();
  root.get_int("format", 1, Bounds::closed(1, 1), "scene format version (1)");
  info.name = root.get_string("name", std::filesystem::path(cfg->file()).stem().string(),
                              "scene name (default: file name without .toml)");
  info.dimension = static_cast<int>(root.get_int("dimension", 3, Bounds::closed(2, 3),
                                                 "2 (x along, z up; y = 0) or 3 (x along, y across, z up)"));
  const int dim = info.dimension;
  info.spacing = root.require_real("spacing", Bounds::positive(), "particle spacing l0 [m]");
  d.end_time = root.require_real("end_time", Bounds::positive(), "simulated time to reach [s]");
  info.gravity = root.get_vector("gravity", dim, Vec3(0, 0, -9.81),  // z is up in 2D too (x, z)
                                 "gravitational acceleration [m/s^2] (default 9.81 m/s^2 downwards)");
  d.solver = root.get_string("solver", "mps", "the pipeline that picks the systems (floe check lists them)");
  d.systems = root.get_string_list("systems", {}, "explicit system list, replacing the solver's pipeline");

  auto domain = root.table("domain", "the box every particle must stay in, for the whole run");
  info.domain_min = domain.require_vector("min", dim, "lower corner [m]");
  info.domain_max = domain.require_vector("max", dim, "upper corner [m]");
  check_box(domain, info.domain_min, info.domain_max, dim);

  for (auto& t : root.tables("fluid_block", "boxes of fluid particles")) {
    FluidBlock b;
    b.min = t.require_vector("min", dim, "lower corner [m]");
    b.max = t.require_vector("max", dim, "upper corner [m]");
    b.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "initial velocity [m/s] (default 0)");
    check_box(t, b.min, b.max, dim);
    for (const auto& o : d.fluid_blocks)
      if (boxes_overlap(b.min, b.max, o.min, o.max, dim)) t.fail("min", "this fluid block overlaps an earlier one");
    d.fluid_blocks.push_back(b);
  }
  for (auto& t : root.tables("tank", "boxes of boundary layers around an interior")) {
    Tank k;
    k.label = checked_name(t, "label", t.get_string("label", fmt::format("tank{}", d.tanks.size()), "name of the solid"));
    k.min = t.require_vector("min", dim, "lower corner of the interior [m]");
    k.max = t.require_vector("max", dim, "upper corner of the interior [m]");
    check_box(t, k.min, k.max, dim);
    k.wall_layers = static_cast<int>(t.get_int("wall_layers", 1, Bounds::closed(1, 4), "layers whose pressure is solved"));
    k.dummy_layers = static_cast<int>(t.get_int("dummy_layers", 2, Bounds::closed(0, 6), "layers behind them"));
    k.open_top = t.get_bool("open_top", true, "no layers above the interior");
    k.material = t.get_string("material", "", "name of its [material.<name>] table (rigid-body contact)");
    d.tanks.push_back(k);
  }
  for (auto& t : root.tables("solid_box", "solid boxes (obstacles, gates)")) {
    SolidBox s;
    s.label = checked_name(t, "label", t.get_string("label", fmt::format("solid{}", d.solid_boxes.size()), "name of the solid"));
    s.min = t.require_vector("min", dim, "lower corner [m]");
    s.max = t.require_vector("max", dim, "upper corner [m]");
    check_box(t, s.min, s.max, dim);
    s.min_layers = static_cast<int>(t.get_int("min_layers", 3, Bounds::closed(1, 10),
                                              "fewest particle layers across (3: wall, dummy, wall)"));
    s.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "prescribed velocity [m/s] (default: fixed)");
    s.motion_start = t.get_real("motion_start", 0.0, Bounds::non_negative(), "time the motion starts [s]");
    s.motion_end = t.get_real("motion_end", d.end_time, Bounds::non_negative(), "time the motion stops [s]");
    if (s.motion_end < s.motion_start) t.fail("motion_end", "must not be before motion_start");
    read_motion_history(t, s, dim);
    s.material = t.get_string("material", "", "name of its [material.<name>] table (rigid-body contact)");
    d.solid_boxes.push_back(s);
  }
  // What a floe and an array of floes share: shape, mass, material, initial motion.
  auto read_floe_body = [&](ConfigTable& t, FloeBox& f) {
    f.shape_name = t.get_string("shape", "cuboid", "shape of the floe: a registered floe shape, which reads its own size keys "
                                                   "(\"cuboid\": size; \"cylinder\": radius, height)");
    FloeShapeArgs shape_args{t, d.info};
    f.shape = registry.create_floe_shape(f.shape_name, shape_args);
    const auto density = t.optional_real("density", Bounds::positive(), "density of the floe [kg/m^3]");
    const auto mass = t.optional_real("mass", Bounds::positive(), "mass of one floe [kg] (3D; per metre of depth in 2D)");
    if (density.has_value() == mass.has_value()) t.fail("density", "give exactly one of density and mass");
    f.density = density.value_or(0.0), f.mass = mass.value_or(0.0);
    f.material = t.require_string("material", "name of its [material.<name>] table");
    f.velocity = t.get_vector("velocity", dim, Vec3::Zero(), "initial velocity of the centre of mass [m/s]");
    f.angular_velocity = t.get_vector("angular_velocity", 3, Vec3::Zero(), "initial angular velocity [rad/s]");
    if (dim == 2 && (f.angular_velocity.x() != 0.0 || f.angular_velocity.z() != 0.0))
      t.fail("angular_velocity", "a 2D floe can only turn about y: give [0, w, 0]");
  };
  // Where a floe starts: `centre` (dim components), or, with `waterline` and `draft_ratio`, the
  // horizontal position only, the height following from floating at that draft. The bottom is
  // put on the nearest plane of the fluid lattice (k l0 above the lowest fluid block), so the
  // water under the floe is packed like the water around it and the floe starts without a gap.
  const double l0 = d.info.spacing;
  auto read_centre = [&](ConfigTable& t, const FloeBox& f) -> Vec3 {
    const auto waterline = t.optional_real("waterline", {}, "z of the still-water surface the floe floats in at t = 0 [m]; "
                                                            "with it, `centre` gives the horizontal position only");
    if (!waterline) return t.require_vector("centre", dim, "centre of the cuboid [m]");
    const double ratio = t.require_real("draft_ratio", Bounds::open_closed(0.0, 1.0),
                                        "fraction of the floe's height below the waterline at t = 0 (its density over the "
                                        "water's, Archimedes: 0.868 for polypropylene in fresh water)");
    const auto c = t.get_real_list("centre", {}, {}, "horizontal position of the centre [m] (x, y; x in 2D)");
    if (c.size() != as_size(dim - 1))
      t.fail("centre", fmt::format("with `waterline` give the horizontal position only: {} number{}", dim - 1, dim == 2 ? "" : "s"));
    const double height = f.shape->extent(l0, dim).z();
    double bottom = *waterline - ratio * height;
    if (!d.fluid_blocks.empty()) {
      double z0 = d.fluid_blocks.front().min.z();
      for (const auto& b : d.fluid_blocks) z0 = std::min(z0, b.min.z());
      bottom = z0 + std::round((bottom - z0) / l0) * l0;
    }
    const Vec3 centre(c[0], dim == 2 ? 0.0 : c[1], bottom + 0.5 * height);
    d.notes.push_back(fmt::format("{}: bottom at z = {:.5g} m, draft {:.4g} m (Archimedes {:.4g} m; the bottom sits on the "
                                  "fluid lattice)",
                                  t.path(), bottom, *waterline - bottom, ratio * height));
    return centre;
  };
  for (auto& t : root.tables("floe", "free rigid cuboids made of particles (ice floes)")) {
    FloeBox f;
    f.label = checked_name(t, "label", t.get_string("label", fmt::format("floe{}", d.floes.size()), "name of the floe (output column `label`)"));
    for (const auto& o : d.floes)
      if (o.label == f.label)
        t.fail("label", fmt::format("'{}' is the label of another floe already: every floe needs its own (its output columns "
                                    "and observables are named by it)",
                                    f.label));
    read_floe_body(t, f);
    f.centre = read_centre(t, f);
    f.rotation_deg = t.get_vector("rotation_deg", 3, Vec3::Zero(), "rotation about x, then y, then z (fixed axes) [deg]");
    if (dim == 2 && (f.rotation_deg.x() != 0.0 || f.rotation_deg.z() != 0.0))
      t.fail("rotation_deg", "a 2D floe can only turn about y: give [0, angle, 0]");
    if (t.has("waterline") && f.rotation_deg != Vec3::Zero())
      t.fail("rotation_deg", "a floe placed by `waterline` floats level: leave rotation_deg out or give `centre` in full");
    f.fixed = t.get_bool("fixed", false, "hold the floe in place: the fluid's force on it is computed, it does not move");
    f.from_array = false, f.table_index = d.floes.size();
    d.floes.push_back(f);
  }
  // Rows (across, y) x columns (along, x) of equal floes with equal gaps, as in the experiment.
  // The spacing of the centres is the floe's size *on the lattice* plus the gap, so the gap
  // survives the rounding of the size to whole particles at any l0. Labels: a letter per row
  // (A at the smallest y), a number per column (1 at the smallest x, the most upstream).
  std::size_t array_index = 0;
  for (auto& t : root.tables("floe_array", "rows x columns of equal floes separated by gaps (the experiment's arrays)")) {
    FloeBox f;
    read_floe_body(t, f);
    const long rows = t.get_int("rows", 1, Bounds::closed(1, 26), "floes across the tank (y), labelled A, B, ...");
    const long cols = t.get_int("columns", 1, Bounds::closed(1, 1000), "floes along the tank (x), numbered 1, 2, ...");
    if (dim == 2 && rows != 1) t.fail("rows", "a 2D array has one row");
    const std::string first_row = t.get_string("first_row", "A", "letter of the first row (a 2D section through the "
                                                                  "middle row of a 3D array: \"B\")");
    if (first_row.size() != 1 || first_row[0] < 'A' || first_row[0] + rows - 1 > 'Z')
      t.fail("first_row", "one capital letter, leaving a letter for every row");
    const double gap = t.require_real("gap", Bounds::positive(), "clear gap between neighbouring floes [m]");
    const double gap_y = t.get_real("gap_across", gap, Bounds::positive(), "gap between rows if it differs [m]");
    const std::string prefix = t.get_string("label_prefix", "", "text put before every label (e.g. \"ice_\")");
    if (!prefix.empty()) checked_name(t, "label_prefix", prefix);
    // The floes' edges are whole particles; where rounding would make the array longer than the
    // region it must fit in (the reservoir), each floe loses particles along that axis.
    auto fit_axis = [&](const char* key, int axis, long count, double gap_here) {
      long n = f.shape->particles_along(axis, l0);
      const auto range = t.get_real_list(key, {}, {}, "the array must fit between these two coordinates [m] (the "
                                                      "reservoir); floes lose particles along this axis until it does");
      if (range.empty()) return n;
      if (range.size() != 2 || !(range[1] > range[0])) t.fail(key, "two coordinates, the lower first");
      if (!f.shape->with_particles_along(axis, n, l0))
        t.fail(key, fmt::format("shape \"{}\" cannot be shortened to fit; accepted with shape = \"cuboid\" only", f.shape_name));
      const double room = range[1] - range[0] - static_cast<double>(count - 1) * gap_here;
      const long n0 = n;
      while (n > 3 && static_cast<double>(count * n) * l0 > room) --n;
      if (n != n0)
        d.notes.push_back(fmt::format("{}: floes {} particles ({:.4g} m) along {} instead of {}, to fit `{}`", t.path(), n,
                                      static_cast<double>(n) * l0, "xyz"[axis], n0, key));
      return n;
    };
    for (int axis = 0; axis < dim - 1; ++axis) {
      const long n = fit_axis(axis == 0 ? "fit_x" : "fit_y", axis, axis == 0 ? cols : rows, axis == 0 ? gap : gap_y);
      if (n != f.shape->particles_along(axis, l0)) f.shape = f.shape->with_particles_along(axis, n, l0);
    }
    const Vec3 centre = read_centre(t, f);
    const Vec3 footprint = f.shape->extent(l0, dim);
    const double pitch_x = footprint.x() + gap, pitch_y = dim == 2 ? 0.0 : footprint.y() + gap_y;
    // Per-floe shifts from the even spacing (the experiment's hand-placed blocks; ensembles vary
    // them): one row per floe in label order A1, A2, ..., B1, ...
    const auto offsets = t.get_rows("offsets", dim == 2 ? 1 : 2, dim == 2 ? "dx" : "dx, dy",
                                    "shift of each floe from the even spacing [m], one row per floe in label order "
                                    "(A1, A2, ..., B1, ...); floes must still not touch");
    if (!offsets.empty() && offsets.size() != as_size(rows * cols))
      t.fail("offsets", fmt::format("has {} rows; the array has {} x {} = {} floes, one row each", offsets.size(), rows, cols,
                                    rows * cols));
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < cols; ++c) {
        FloeBox g = f;
        g.label = prefix + std::string(1, static_cast<char>(first_row[0] + r)) + std::to_string(c + 1);
        g.centre = centre + Vec3((static_cast<double>(c) - 0.5 * static_cast<double>(cols - 1)) * pitch_x,
                                 (static_cast<double>(r) - 0.5 * static_cast<double>(rows - 1)) * pitch_y, 0.0);
        if (!offsets.empty()) {
          const auto& o = offsets[as_size(r * cols + c)];
          g.centre += Vec3(o[0], dim == 2 ? 0.0 : o[1], 0.0);
        }
        for (const auto& o : d.floes)
          if (o.label == g.label) t.fail("label_prefix", fmt::format("floe label '{}' is used twice; give a label_prefix", g.label));
        g.from_array = true, g.table_index = array_index;
        d.floes.push_back(g);
      }
    ++array_index;
  }
  d.ensemble = read_ensemble(root, *cfg);
  auto out = root.table("output", "what is written and how often");
  d.output.every = out.get_real("every", 0.02, Bounds::positive(), "simulated seconds between outputs");
  d.output.snapshot_every = out.get_real("snapshot_every", d.output.every, Bounds::positive(),
                                         "simulated seconds between HDF5 snapshots (default: every)");
  d.output.snapshots = out.get_bool("snapshots", true, "write HDF5 snapshots + XDMF");
  d.output.diagnostics_every = out.get_int("diagnostics_every", 1, Bounds::closed(1, 1e9), "steps between diagnostics rows");
  d.output.checkpoint_every = out.get_real("checkpoint_every", d.end_time / 10, Bounds::non_negative(),
                                           "simulated seconds between checkpoints DIR/checkpoint.h5 for `floe resume` "
                                           "(default: end_time / 10; 0: none but the one written when a run is stopped)");
  std::unordered_set<std::string> observable_names;  // a set: a scene may declare very many
  for (auto& t : root.tables("observable", "quantities measured at every output time")) {
    ObservableSpec o{t.require_string("type", "observable type: the system observe/<type> computes it"),
                     t.require_string("name", "column name in observables.csv and summary.json"), t};
    checked_name(t, "name", o.name);
    if (!observable_names.insert(o.name).second) t.fail("name", fmt::format("observable '{}' is declared twice", o.name));
    d.observables.push_back(std::move(o));
  }
  // Outputs: a step writes every output time it passed, so a tiny interval would loop for ever.
  constexpr double kMostOutputs = 1e7;
  if (d.end_time / d.output.every > kMostOutputs)
    out.fail("every", fmt::format("{} s gives {:.3g} outputs over end_time = {} s; accepted: at most {:.0g} (every >= {:.3g} s)",
                                  d.output.every, d.end_time / d.output.every, d.end_time, kMostOutputs, d.end_time / kMostOutputs));
  if (d.output.checkpoint_every > 0 && d.end_time / d.output.checkpoint_every > kMostOutputs)
    out.fail("checkpoint_every", fmt::format("{} s gives {:.3g} checkpoints over end_time = {} s; accepted: at most {:.0g} "
                                             "(or 0: none)", d.output.checkpoint_every,
                                             d.end_time / d.output.checkpoint_every, d.end_time, kMostOutputs));
  if (d.end_time / d.output.snapshot_every > kMostOutputs)
    out.fail("snapshot_every", fmt::format("{} s gives {:.3g} snapshots over end_time = {} s; accepted: at most {:.0g}",
                                           d.output.snapshot_every, d.end_time / d.output.snapshot_every, d.end_time, kMostOutputs));
  check_particle_estimate(d, root);
  return d;
}

void build_particles(SceneDescription& d, ParticleStore& store, BodyStore& bodies) {
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  ConfigTable root(d.config, &d.config->root(), "", "");
  std::vector<Point> solid, fluid;

  auto tanks = root.tables("tank", "");
  for (std::size_t ti = 0; ti < d.tanks.size(); ++ti) {
    const Tank& k = d.tanks[ti];
    const Index body = static_cast<Index>(bodies.bodies.size());
    Body tank_body;
    tank_body.label = k.label;
    tank_body.material = k.material;
    bodies.bodies.push_back(std::move(tank_body));
    const int L = k.wall_layers + k.dummy_layers;
    const auto n = lattice_counts(tanks[ti], "max", k.max - k.min, l0, dim);
    d.notes.push_back(fmt::format("tank '{}': interior {:.4g} x {:.4g} x {:.4g} m on the lattice ({} x {} x {} cells)",
                                  k.label, static_cast<double>(n[0]) * l0, dim == 2 ? 0.0 : static_cast<double>(n[1]) * l0,
                                  static_cast<double>(n[2]) * l0, n[0], n[1], n[2]));
    const long ylo = dim == 2 ? 0 : -L, yhi = dim == 2 ? 1 : n[1] + L;
    const long ztop = k.open_top ? n[2] : n[2] + L;
    for (long i = -L; i < n[0] + L; ++i)
      for (long j = ylo; j < yhi; ++j)
        for (long m = -L; m < ztop; ++m) {
          auto outside = [](long idx, long count) { return idx < 0 ? -idx : (idx >= count ? idx - count + 1 : 0L); };
          long layer = std::max(outside(i, n[0]), outside(m, n[2]));
          if (dim == 3) layer = std::max(layer, outside(j, n[1]));
          if (layer == 0) continue;
          const Vec3 r = lattice_point(k.min, i, j, m, l0, dim);
          solid.push_back({r, Vec3::Zero(), layer <= k.wall_layers ? ParticleKind::Wall : ParticleKind::Dummy, body});
        }
  }

  struct Exclusion {
    Vec3 lo, hi;
  };
  std::vector<Exclusion> exclusions;
  auto boxes = root.tables("solid_box", "");
  for (std::size_t si = 0; si < d.solid_boxes.size(); ++si) {
    const SolidBox& s = d.solid_boxes[si];
    const Index body = static_cast<Index>(bodies.bodies.size());
    Body b;
    b.label = s.label;
    b.material = s.material;
    if (s.velocity.squaredNorm() > 0.0) {
      b.motion = BodyMotion::Prescribed;
      b.prescribed.push_back({s.motion_start, s.motion_end, s.velocity});
    } else if (!s.history.empty()) {
      b.motion = BodyMotion::Prescribed;
      b.history = s.history;
    }
    const auto n = lattice_counts(boxes[si], "max", s.max - s.min, l0, dim, s.min_layers);
    d.notes.push_back(fmt::format("solid '{}': {:.4g} x {:.4g} x {:.4g} m on the lattice{}", s.label,
                                  static_cast<double>(n[0]) * l0, dim == 2 ? 0.0 : static_cast<double>(n[1]) * l0,
                                  static_cast<double>(n[2]) * l0,
                                  !b.history.empty()
                                      ? fmt::format(", moving with a {} history from {} s to {} s",
                                                    b.history.kind() == MotionHistory::Kind::Velocity ? "velocity" : "position",
                                                    b.history.t_first(), b.history.t_last())
                                  : b.motion == BodyMotion::Prescribed ? fmt::format(", moving at ({:.3g}, {:.3g}, {:.3g}) m/s from {} s to {} s",
                                                                                   s.velocity.x(), s.velocity.y(), s.velocity.z(),
                                                                                   s.motion_start, s.motion_end)
                                                                     : ""));
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (long i = 0; i < n[0]; ++i)
      for (long j = 0; j < n[1]; ++j)
        for (long m = 0; m < n[2]; ++m) {
          const Vec3 r = lattice_point(s.min, i, j, m, l0, dim);
          const bool surface = on_lattice_surface(i, j, m, n, dim);
          const Vec3 u = b.motion == BodyMotion::Prescribed ? b.prescribed_velocity(0.0) : Vec3::Zero();
          solid.push_back({r, u, surface ? ParticleKind::Wall : ParticleKind::Dummy, body});
          lo = lo.cwiseMin(r), hi = hi.cwiseMax(r);
        }
    exclusions.push_back({lo.array() - kOverlapFraction * l0, hi.array() + kOverlapFraction * l0});
    bodies.bodies.push_back(std::move(b));
  }

  // Free rigid bodies: their shape's lattice in the body frame, shell = floe wall, inside = floe inner.
  struct FloeFrame {
    Vec3 centre;
    Mat3 rotation;
    const FloeShape* shape;
    std::string label;
  };
  std::vector<FloeFrame> frames;
  auto single_floe_tables = root.tables("floe", "");
  auto floe_array_tables = root.tables("floe_array", "");
  auto floe_table = [&](const FloeBox& f) -> ConfigTable& {
    return f.from_array ? floe_array_tables[f.table_index] : single_floe_tables[f.table_index];
  };
  const Index first_floe_body = static_cast<Index>(bodies.bodies.size());
  for (std::size_t fi = 0; fi < d.floes.size(); ++fi) {
    const FloeBox& f = d.floes[fi];
    const Index body = static_cast<Index>(bodies.bodies.size());
    Body b;
    b.label = f.label;
    b.motion = f.fixed ? BodyMotion::Fixed : BodyMotion::Free;
    b.material = f.material;
    const Eigen::Quaterniond q = Eigen::AngleAxisd(f.rotation_deg.z() * M_PI / 180.0, Vec3::UnitZ()) *
                                 Eigen::AngleAxisd(f.rotation_deg.y() * M_PI / 180.0, Vec3::UnitY()) *
                                 Eigen::AngleAxisd(f.rotation_deg.x() * M_PI / 180.0, Vec3::UnitX());
    b.orientation = q.normalized();
    const Mat3 rot = b.orientation.toRotationMatrix();
    const Vec3 extent = f.shape->extent(l0, dim);
    for (int a = 0; a < 3; ++a) {
      const long across = std::lround(extent[a] / l0);
      if (!(dim == 2 && a == 1) && across < 3)
        floe_table(f).fail(f.shape_name == "cuboid" ? "size" : "shape",
                           fmt::format("floe '{}' is only {} particle(s) across along {} at l0 = {} m; a floe needs at least 3 "
                                       "(a wall shell around inner particles): use a smaller spacing",
                                       f.label, across, "xyz"[a], l0));
    }
    const ShapeLattice lattice = f.shape->lattice(l0, dim);
    const double cells = static_cast<double>(lattice.offset.size());
    const double volume = cells * std::pow(l0, dim);
    b.mass = f.mass > 0.0 ? f.mass : f.density * volume;
    const double mp = b.mass / cells;
    for (std::size_t k = 0; k < lattice.offset.size(); ++k) {
      const Vec3& o = lattice.offset[k];  // centred on the CM
      // Each particle stands for its cubic cell: point inertia + the cell's own (l0^2 / 6),
      // which makes the sum the exact inertia of the union of the cells.
      b.inertia_body += mp * ((o.squaredNorm() + l0 * l0 / 6.0) * Mat3::Identity() - o * o.transpose());
      solid.push_back({f.centre + rot * o, f.velocity + f.angular_velocity.cross(rot * o),
                       lattice.shell[k] ? ParticleKind::FloeWall : ParticleKind::FloeInner, body});
      solid.back().offset = o;
    }
    b.com = f.centre;
    b.velocity = f.velocity;
    b.angular_velocity = f.angular_velocity;
    b.angular_momentum = b.inertia_world() * f.angular_velocity;
    d.notes.push_back(fmt::format("floe '{}': {} on the lattice, {} particles, mass {:.4g} kg{}", f.label,
                                  f.shape->describe(l0, dim), lattice.offset.size(), b.mass, dim == 2 ? " per m" : ""));
    frames.push_back({f.centre, rot, f.shape.get(), f.label});
    bodies.bodies.push_back(std::move(b));
  }
  auto inside_floe = [&](const Vec3& r, const FloeFrame& fr) {
    return fr.shape->near(fr.rotation.transpose() * (r - fr.centre), kOverlapFraction * l0, l0, dim);
  };
  // Floes must not overlap each other or leave a tank's interior at the start.
  for (const auto& p : solid) {
    if (p.kind != ParticleKind::FloeWall) continue;
    const Body& b = bodies.bodies[as_size(p.body)];
    auto& table = floe_table(d.floes[as_size(p.body - first_floe_body)]);
    for (std::size_t k = 0; k < frames.size(); ++k)
      if (frames[k].label != b.label && inside_floe(p.r, frames[k]))
        table.fail("centre", fmt::format("floes '{}' and '{}' overlap at the start (particles closer than {:.2g} l0); "
                                                  "move them apart", b.label, frames[k].label, kOverlapFraction));
    for (const Tank& k : d.tanks) {
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        if (dim == 2 && a == 1) continue;
        const double lo = k.min[a] + 0.5 * l0 - 1e-9, hi = k.max[a] - 0.5 * l0 + 1e-9;
        if (p.r[a] < lo || (p.r[a] > hi && !(a == 2 && k.open_top))) in = false;
      }
      if (!in)
        table.fail("centre", fmt::format("floe '{}' reaches outside the interior of tank '{}' at ({:.4g}, {:.4g}, {:.4g}) m",
                                                  b.label, k.label, p.r.x(), p.r.y(), p.r.z()));
    }
    // Nor start inside a solid box (a gate): its particles and the floe's would overlap.
    for (std::size_t si = 0; si < exclusions.size(); ++si) {
      bool in = true;
      for (int a = 0; a < 3; ++a)
        if (!(dim == 2 && a == 1) && (p.r[a] <= exclusions[si].lo[a] || p.r[a] >= exclusions[si].hi[a])) in = false;
      if (in)
        table.fail("centre", fmt::format("floe '{}' overlaps solid box '{}' at the start (particles closer than {:.2g} l0) "
                                         "at ({:.4g}, {:.4g}, {:.4g}) m; move it clear",
                                         b.label, d.solid_boxes[si].label, kOverlapFraction, p.r.x(), p.r.y(), p.r.z()));
    }
  }

  auto blocks = root.tables("fluid_block", "");
  for (std::size_t fi = 0; fi < d.fluid_blocks.size(); ++fi) {
    const FluidBlock& f = d.fluid_blocks[fi];
    const auto n = lattice_counts(blocks[fi], "max", f.max - f.min, l0, dim);
    for (const Tank& k : d.tanks) {
      if (!boxes_overlap(f.min, f.max, k.min, k.max, dim)) continue;
      constexpr double eps = 1e-9;
      bool inside = f.min.x() >= k.min.x() - eps && f.max.x() <= k.max.x() + eps && f.min.z() >= k.min.z() - eps &&
                    (k.open_top || f.max.z() <= k.max.z() + eps);
      if (dim == 3) inside = inside && f.min.y() >= k.min.y() - eps && f.max.y() <= k.max.y() + eps;
      if (!inside)
        blocks[fi].fail("max", fmt::format("the fluid block reaches into the walls of tank '{}' (interior "
                                           "[{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] m)",
                                           k.label, k.min.x(), k.max.x(), k.min.y(), k.max.y(), k.min.z(), k.max.z()));
    }
    for (long i = 0; i < n[0]; ++i)
      for (long j = 0; j < n[1]; ++j)
        for (long m = 0; m < n[2]; ++m) {
          const Vec3 r = lattice_point(f.min, i, j, m, l0, dim);
          bool excluded = false;
          for (const auto& fr : frames) excluded = excluded || inside_floe(r, fr);
          for (const auto& e : exclusions) {
            bool in = true;
            for (int a = 0; a < 3; ++a)
              if (!(dim == 2 && a == 1) && (r[a] <= e.lo[a] || r[a] >= e.hi[a])) in = false;
            excluded = excluded || in;
          }
          if (!excluded) fluid.push_back({r, f.velocity, ParticleKind::Fluid, -1});
        }
  }

  // Everything inside the domain, moving solids over their whole trajectory.
  auto domain = root.table("domain", "");
  auto check_inside = [&](const Vec3& r, const std::string& what) {
    for (int a = 0; a < 3; ++a) {
      if (dim == 2 && a == 1) continue;
      if (r[a] < d.info.domain_min[a] || r[a] > d.info.domain_max[a])
        domain.fail(r[a] < d.info.domain_min[a] ? "min" : "max",
                    fmt::format("{} lies outside the domain ({} = {:.4g} m, domain [{:.4g}, {:.4g}] m); enlarge [domain]",
                                what, "xyz"[a], r[a], d.info.domain_min[a], d.info.domain_max[a]));
    }
  };
  for (const auto& p : fluid) check_inside(p.r, "a fluid particle");
  for (const auto& p : solid) {
    const Body& b = bodies.bodies[as_size(p.body)];
    check_inside(p.r, fmt::format("a particle of solid '{}'", b.label));
    if (!b.history.empty()) {
      // The displacement's extremes lie at the table's points, where a velocity changes sign, or
      // at the end time.
      Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
      for (double te : b.history.extreme_times(d.end_time)) {
        const Vec3 x = b.history.displacement(te);
        lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      }
      check_inside(p.r + lo, fmt::format("during its prescribed motion, a particle of solid '{}'", b.label));
      check_inside(p.r + hi, fmt::format("during its prescribed motion, a particle of solid '{}'", b.label));
    } else if (b.motion == BodyMotion::Prescribed) {
      Vec3 travel = Vec3::Zero();
      for (const auto& seg : b.prescribed)
        travel += seg.velocity * std::max(0.0, std::min(seg.t_end, d.end_time) - seg.t_begin);
      check_inside(p.r + travel, fmt::format("at the end of its prescribed motion, a particle of solid '{}'", b.label));
    }
  }

  // Lay the particles out kind by kind: fluid | wall | dummy | floe wall | floe inner.
  std::array<Index, kParticleKindCount> count{};
  count[0] = static_cast<Index>(fluid.size());
  for (const auto& p : solid) ++count[as_size(p.kind)];
  store.set_layout(count);
  auto& pos = store.declare<Position>();
  auto& vel = store.declare<Velocity>();
  auto& kind = store.declare<Kind>();
  auto& bid = store.declare<BodyId>();
  auto& pid = store.declare<ParticleId>();
  auto& off = store.declare<BodyOffset>();
  std::array<Index, kParticleKindCount> next{};
  for (std::size_t k = 0; k < kParticleKindCount; ++k) next[k] = store.range(static_cast<ParticleKind>(k)).begin;
  auto place = [&](const Point& p) {
    const Index i = next[as_size(p.kind)]++;
    pos[as_size(i)] = p.r;
    vel[as_size(i)] = p.u;
    kind[as_size(i)] = static_cast<std::uint8_t>(p.kind);
    bid[as_size(i)] = p.body;
    off[as_size(i)] = p.offset;
    if (p.body >= 0) bodies.bodies[as_size(p.body)].particles.push_back(i);
  };
  for (const auto& p : fluid) place(p);
  for (const auto& p : solid) place(p);
  // A particle's id is its index at the start: ids follow the layout, and name a particle
  // across the fluid's later reorderings.
  for (std::size_t i = 0; i < pid.size(); ++i) pid[i] = static_cast<Index>(i);
}

}  // namespace engine
