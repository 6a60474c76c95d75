// SPDX-License-Identifier: MIT
#include "systems/scene/tank.hpp"

#include "systems/scene/lattice.hpp"
#include "systems/components/particle_kind.hpp"

namespace systems::scene {

using engine::Bounds;

void Tanks::read(engine::ConfigTable& root, engine::SceneDescription& d, const engine::SystemRegistry&) {
  const int dim = d.info.dimension;
  for (auto& t : root.tables("tank", "boxes of boundary layers around an interior")) {
    Tank k;
    k.label = engine::checked_name(t, "label", t.get_string("label", fmt::format("tank{}", tanks.size()), "name of the solid"));
    k.min = t.require_vector("min", dim, "lower corner of the interior [m]");
    k.max = t.require_vector("max", dim, "upper corner of the interior [m]");
    check_box(t, k.min, k.max, dim);
    k.wall_layers = static_cast<int>(t.get_int("wall_layers", 1, Bounds::closed(1, 4), "layers whose pressure is solved"));
    k.dummy_layers = static_cast<int>(t.get_int("dummy_layers", 2, Bounds::closed(0, 6), "layers behind them"));
    k.open_top = t.get_bool("open_top", true, "no layers above the interior");
    k.material = t.get_string("material", "", "name of its [material.<name>] table (rigid-body contact)");
    tanks.push_back(k);
  }
}

double Tanks::particle_count(const engine::SceneInfo& scene) const {
  const double l0 = scene.spacing;
  double count = 0.0;
  for (const auto& k : tanks) {
    const double layers = static_cast<double>(k.wall_layers + k.dummy_layers) * l0;
    const Vec3 pad = Vec3::Constant(layers);
    Vec3 top = k.max + pad;
    if (k.open_top) top.z() = k.max.z();  // no lid: the walls end at the interior's top
    const double outer = box_cells(k.min - pad, top, l0, scene.dimension);
    count += std::isfinite(outer) ? outer - box_cells(k.min, k.max, l0, scene.dimension) : outer;
  }
  return count;
}

void Tanks::build(engine::SceneLayout& layout) {
  auto& d = layout.description;
  const int dim = d.info.dimension;
  const double l0 = d.info.spacing;
  auto tables = layout.root.tables("tank", "");
  for (std::size_t ti = 0; ti < tanks.size(); ++ti) {
    Tank& k = tanks[ti];
    engine::Body tank_body;
    tank_body.label = k.label;
    tank_body.material = k.material;
    k.body = layout.add_body(std::move(tank_body), fmt::format("tank '{}'", k.label));
    const int L = k.wall_layers + k.dummy_layers;
    const auto n = lattice_counts(tables[ti], "max", k.max - k.min, l0, dim);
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
          layout.solid.push_back(
              {r, Vec3::Zero(), layer <= k.wall_layers ? ParticleKind::Wall : ParticleKind::Dummy, k.body});
        }
    layout.interiors.push_back({k.label, k.min, k.max, k.open_top, static_cast<double>(L) * l0});
  }
}

const std::vector<Tank>& tanks(const engine::SceneDescription& d) {
  static const std::vector<Tank> none;
  const auto* p = d.find<Tanks>();
  return p ? p->tanks : none;
}

}  // namespace systems::scene
