// SPDX-License-Identifier: MIT
#pragma once
#include "engine/registry/registry.hpp"
#include "systems/components/dem.hpp"

#include <string>
#include <vector>

namespace systems::couple {

/// The load on every [[structure]] at every step, written to DIR/structures.csv (one row a
/// step) and DIR/structure_contacts.csv (one row per floe touching a structure in the step):
///  * from the water: F_w = -sum_k P_face (l0)^(d-1) n_face over the structure's wall
///    particles' exposed faces, M_w = sum (r_k - r_c) x dF (couple/pressure_force's face sum,
///    Eq. 30-31's rule for a floe, computed the same way for a structure; with
///    collision_reaction, plus the momentum the fluid's collisions give its particles);
///  * from the floes: the reaction of their contact pairs with the structure's particles
///    (Eqs. 19-27), F_f = -(1/dt) sum over the step's sub-steps of sum_pairs F_kl dt_s: the
///    mean over the fluid step dt, so that F_f dt is exactly the momentum the floes' contacts
///    gave the structure in the step (what they lost to it);
///  * moments about the structure's centre r_c (its `centre`, moved with it).
///  * the floes' peak: per component, their total force and moment at the sub-step where its
///    magnitude was largest in the step (a contact of t_c ~ 0.3 ms peaks inside a fluid step
///    of 0.5-1 ms, whose mean force is only impulse / dt).
/// Units: N, N m (per metre of depth in 2D). structures.csv columns: step, t, then for each
/// structure <label>_{fx,fy,fz,mx,my,mz}_{water,floes,floes_peak} (2D: fx, fz, my). structure_contacts.csv:
/// step, t, structure (0-based, in the order of the [[structure]] tables), floe (0-based, in
/// the order `floe check` lists the floes), fx, fy, fz, mx, my, mz.
/// The water's face sum needs each wall particle's exposed faces (WallArea), which
/// dem/contact_search computes in its setup for every body; in a scene without floes (no
/// contact search) this system computes them in its own setup instead.
/// On several ranks the contact reactions are summed over the ranks (rank order, the same bits
/// on every rank); the water's are summed by couple/pressure_force.
class StructureLoads final : public engine::SystemBase<StructureLoads> {
 public:
  static constexpr std::string_view kName = "couple/structure_loads";
  static constexpr engine::Phase kPhase = engine::Phase::Couple;  // after the sub-cycle, every step
  explicit StructureLoads(engine::SystemArgs& a);
  void declare(engine::AccessList& a) const override;
  void setup(engine::StepContext& ctx) override;
  void run(engine::StepContext& ctx) override;
  bool runs_on_ranks() const override { return true; }

 private:
  struct Entry {
    std::string label;
    std::size_t body = 0;
  };
  std::vector<Entry> structures_;
  std::vector<std::size_t> floe_number_;  ///< per body record: its place in the floe list (or npos)
  int dim_ = 3, ranks_ = 1;
  bool lays_wall_faces_ = false;  ///< no dem/contact_search in the scene: the wall faces are ours to compute
  std::size_t series_ = 0, contacts_series_ = 0;
  std::vector<double> records_, peak_records_;
};

}  // namespace systems::couple
