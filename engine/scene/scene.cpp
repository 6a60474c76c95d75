// SPDX-License-Identifier: MIT
#include "engine/scene/scene.hpp"

#include "engine/store/core_components.hpp"
#include "engine/registry/registry.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include <sys/resource.h>
#include <unistd.h>

namespace engine {

namespace {

void check_box(ConfigTable& t, const Vec3& lo, const Vec3& hi, int dim) {
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    if (!(hi[a] > lo[a])) t.fail("max", fmt::format("must be greater than min in every coordinate (axis {})", "xyz"[a]));
  }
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
  const double l0 = d.info.spacing;
  double count = 0.0;
  for (const auto& p : d.primitives) count += p->particle_count(d.info);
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
  checked_name(root, "name", info.name);
  info.dimension = static_cast<int>(root.get_int("dimension", 3, Bounds::closed(2, 3),
                                                 "2 (x along, z up; y = 0) or 3 (x along, y across, z up)"));
  const int dim = info.dimension;
  info.spacing = root.require_real("spacing", Bounds::positive(), "particle spacing l0 [m]");
  d.end_time = root.require_real("end_time", Bounds::positive(), "simulated time to reach [s]");
  info.gravity = root.get_vector("gravity", dim, Vec3(0, 0, -9.81),  // z is up in 2D too (x, z)
                                 "gravitational acceleration [m/s^2] (default 9.81 m/s^2 downwards)");
  d.solver = root.get_string("solver", "mps", "the pipeline that picks the systems (floe check lists them)");
  d.systems = root.get_string_list("systems", {}, "explicit system list, replacing the solver's pipeline");  // [] refused

  auto domain = root.table("domain", "the box every particle must stay in, for the whole run");
  info.domain_min = domain.require_vector("min", dim, "lower corner [m]");
  info.domain_max = domain.require_vector("max", dim, "upper corner [m]");
  check_box(domain, info.domain_min, info.domain_max, dim);
  for (int a = 0; a < 3; ++a) {
    if (dim == 2 && a == 1) continue;
    const double extent = info.domain_max[a] - info.domain_min[a];
    if (!(info.spacing < extent))
      root.fail("spacing", fmt::format("l0 = {:.4g} m is not smaller than the domain ({:.4g} m along {}); accepted: a spacing "
                                       "below the domain's size", info.spacing, extent, "xyz"[a]));
  }

  // The geometry: every registered primitive reads its own tables, in registration order.
  for (const auto& e : registry.primitives()) {
    d.primitives.push_back(e.factory());
    d.primitives.back()->read(root, d, registry);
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

Index SceneLayout::add_body(Body b, std::string what) {
  description.bodies.push_back({std::move(what), b.material});
  bodies.bodies.push_back(std::move(b));
  return static_cast<Index>(bodies.bodies.size() - 1);
}

void build_particles(SceneDescription& d, ParticleStore& store, BodyStore& bodies, const std::vector<std::string>& kinds) {
  const int dim = d.info.dimension;
  ConfigTable root(d.config, &d.config->root(), "", "");
  SceneLayout layout{d, bodies, root, {}, {}, {}, {}};
  // Solids first (tanks, boxes, floes: each body's particles together), the fill last, so the
  // fluid can leave room for every solid.
  for (const auto stage : {ScenePrimitive::Stage::Solid, ScenePrimitive::Stage::Fill})
    for (const auto& p : d.primitives)
      if (p->stage() == stage) p->build(layout);
  const auto& fluid = layout.fluid;
  const auto& solid = layout.solid;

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
    if (b.turns()) {
      // For the small turns of a paddle (well inside +-90 degrees) a particle's coordinates
      // take their extremes at the angle's extremes (or at rest, checked above).
      for (double te : b.rotation.extreme_times(d.end_time))
        check_inside(b.turned(p.r, b.hinge_angle(te)), fmt::format("during its prescribed turn, a particle of solid '{}'", b.label));
    } else if (!b.history.empty()) {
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

  // Lay the particles out kind by kind, in the order of the kind numbers.
  std::vector<Index> count(kinds.size(), 0);
  for (const auto* points : {&fluid, &solid})
    for (const auto& p : *points) {
      if (p.kind >= kinds.size())
        throw std::logic_error(fmt::format("a scene primitive laid a particle of kind {}; {} kinds are registered", p.kind,
                                           kinds.size()));
      ++count[p.kind];
    }
  store.set_layout(kinds, count);
  auto& pos = store.declare<Position>();
  auto& vel = store.declare<Velocity>();
  auto& kind = store.declare<Kind>();
  auto& bid = store.declare<BodyId>();
  auto& pid = store.declare<ParticleId>();
  auto& off = store.declare<BodyOffset>();
  std::vector<Index> next(kinds.size(), 0);
  for (std::size_t k = 0; k < kinds.size(); ++k) next[k] = store.range(k).begin;
  auto place = [&](const ScenePoint& p) {
    const Index i = next[p.kind]++;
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
