// SPDX-License-Identifier: MIT
/// @file The one registry file: one line per built-in system, and the solver pipelines.
#include "systems/register_builtin.hpp"

#include "engine/scene/scene.hpp"

#include "systems/components/particle_kind.hpp"
#include "systems/couple/pressure_force.hpp"
#include "systems/couple/structure_loads.hpp"
#include "systems/dem/contact_force.hpp"
#include "systems/dem/contact_search.hpp"
#include "systems/dem/frame_step.hpp"
#include "systems/dem/rigid_integrate.hpp"
#include "systems/dem/subcycle.hpp"
#include "systems/motion/prescribed.hpp"
#include "systems/mps/collision.hpp"
#include "systems/mps/correction.hpp"
#include "systems/mps/free_surface.hpp"
#include "systems/mps/number_density.hpp"
#include "systems/mps/prediction.hpp"
#include "systems/mps/pressure_gradient.hpp"
#include "systems/mps/pressure_poisson.hpp"
#include "systems/mps/time_step.hpp"
#include "systems/neighbour/cell_list.hpp"
#include "systems/observe/contact_time.hpp"
#include "systems/observe/draft.hpp"
#include "systems/observe/drift.hpp"
#include "systems/observe/energy_gain.hpp"
#include "systems/observe/fluid_energy.hpp"
#include "systems/observe/front_arrival.hpp"
#include "systems/observe/max_displacement.hpp"
#include "systems/observe/probe_pressure.hpp"
#include "systems/observe/rebound_ratio.hpp"
#include "systems/observe/slide_accel.hpp"
#include "systems/observe/surface_profile.hpp"
#include "systems/observe/surge_front.hpp"
#include "systems/observe/volume_error.hpp"
#include "systems/observe/water_level.hpp"
#include "systems/observe/wave_height.hpp"
#include "systems/observe/wave_period.hpp"
#include "systems/observe/reflection.hpp"
#include "systems/observe/floe_motion.hpp"
#include "systems/observe/structure_load.hpp"
#include "systems/scene/floe.hpp"
#include "systems/scene/fluid_block.hpp"
#include "systems/scene/solid_box.hpp"
#include "systems/scene/structure.hpp"
#include "systems/scene/tank.hpp"
#include "systems/scene/wavemaker.hpp"
#include "systems/scene/damping_zone.hpp"
#include "systems/waves/damping_zone.hpp"
#include "systems/shapes/cuboid.hpp"
#include "systems/shapes/cylinder.hpp"

namespace systems {

void register_builtin(engine::SystemRegistry& r) {
  r.add<mps::TimeStep>("CFL time step, Eq. 32");
  r.add<neighbour::CellList>("cell-linked neighbour list with Verlet skin, sorts fluid by cell");
  r.add<mps::Prediction>("viscosity + gravity prediction, Eqs. 5-7");
  r.add<waves::DampingZone>("absorbing beach: fluid velocity relaxed to rest in a [[damping_zone]]");
  r.add<motion::Prescribed>("solids with a prescribed velocity (gate)");
  r.add<dem::RigidIntegrate>("Newton-Euler of free rigid bodies, Eqs. 3-4");
  r.add<dem::FrameStep>("outer time step of a scene without fluid");
  r.add<dem::ContactSearch>("candidate contact pairs and the Eq. 33 sub-step limit");
  r.add<dem::ContactForce>("Hertz normal + friction contact forces, Eqs. 19-27");
  r.add<dem::SubCycle>("rigid-body sub-cycle: an inner graph run N_dt times, Eq. 33");
  r.add<couple::PressureForce>("pressure force and torque on floes, Eqs. 30-31");
  r.add<couple::StructureLoads>("each structure's load from the water and the floes, every step (structures.csv)");
  r.add<mps::Collision>("collision of close particles, Eqs. 11-13");
  r.add<mps::NumberDensitySum>("particle number density, Eq. 9");
  r.add<mps::FreeSurfaceDetection>("NPCD free-surface detection, Eqs. 28-29");
  r.add<mps::PressurePoisson>("pressure Poisson equation by PCG, Eqs. 14-15");
  r.add<mps::CorrectedPressureGradient>("corrected pressure gradient, Eq. 18");
  r.add<mps::Correction>("pressure correction, Eqs. 16-17");
  r.add<observe::ProbePressure>("pressure at a point");
  r.add<observe::SurgeFront>("surge-front position on the bed");
  r.add<observe::WaterLevel>("water level at a gauge");
  r.add<observe::VolumeError>("relative fluid volume error");
  r.add<observe::ReboundRatio>("rebound ratio of a floe's first contact");
  r.add<observe::ContactTime>("duration of a floe's first contact");
  r.add<observe::SlideAccel>("sliding acceleration of a floe along a direction");
  r.add<observe::Drift>("largest displacement of a floe from its start");
  r.add<observe::EnergyGain>("largest gain of the floes' mechanical energy");
  r.add<observe::Draft>("draft of a floating floe");
  r.add<observe::MaxDisplacement>("largest displacement of every floe along an axis over a window");
  r.add<observe::FrontArrival>("time the surge front reaches a wall");
  r.add<observe::FluidEnergy>("mechanical energy of the water and its largest gain");
  r.add<observe::SurfaceProfile>("free-surface profile along x at given times (CSV)");
  r.add<observe::WaveHeight>("mean zero-up-crossing wave height at a gauge over a window");
  r.add<observe::WavePeriod>("mean zero-up-crossing wave period at a gauge over a window");
  r.add<observe::Reflection>("reflection coefficient from two gauges (Goda & Suzuki 1976)");
  r.add<observe::FloeMotion>("a floe's heave, surge, pitch amplitude or drift velocity in regular waves");
  r.add<observe::StructureLoad>("peak or impulse of a structure's load over a window");

  // Body loads: a force and torque per body, summed by dem/rigid_integrate (bodies.csv fh.., fc..).
  r.add_body_load("hydro", "fh", "pressure force and torque of the fluid, Eqs. 30-31 (couple/pressure_force)");
  r.add_body_load("contact", "fc", "contact forces and torques, Eqs. 19-27 (dem/contact_force)");

  // The particle kinds, in the order the store keeps their ranges.
  r.set_particle_kinds(particle_kind_names());

  // Scene primitives: the geometry's arrays of tables, read in this order (a floe placed by its
  // waterline sits on the fluid blocks' lattice) and built solids first, the fluid last. Bodies
  // are numbered in this order: tanks, solid boxes, wavemakers, structures, floes.
  r.add_primitive<scene::FluidBlocks>("[[fluid_block]]: a box of fluid particles");
  r.add_primitive<scene::Tanks>("[[tank]]: wall and dummy layers around an interior");
  r.add_primitive<scene::SolidBoxes>("[[solid_box]]: a fixed or moving solid box (obstacle, gate)");
  r.add_primitive<scene::Wavemakers>("[[wavemaker]]: a piston paddle making regular waves of a height and period");
  r.add_primitive<scene::Structures>("[[structure]]: a fixed or moving solid of a registered shape whose loads are recorded (a pier)");
  r.add_primitive<scene::DampingZones>("[[damping_zone]]: an absorbing beach (no particles)");
  r.add_primitive<scene::Floes>("[[floe]], [[floe_array]]: free rigid bodies of a registered shape");

  // Floe shapes: the `shape` key of [[floe]] and [[floe_array]].
  auto& floe_shapes = r.extension<scene::FloeShapes>();
  floe_shapes.add<shapes::Cuboid>("a box: size = [x, y, z]");
  floe_shapes.add<shapes::Cylinder>("vertical axis: radius, height; 3D");

  // The MPS fluid step (paper §4.1, Fig. 6), with only what the scene needs.
  r.set_pipeline(
      "mps",
      [](const engine::SceneDescription& d) {
        // On several ranks (MPI build, systems/parallel/): the halo is rebuilt with the neighbour
        // list, each column a later operator reads at neighbours is refreshed after its writer,
        // and the PPE is solved over the ranks.
        const bool ranks = d.info.ranks > 1;
        std::vector<std::string> s{"mps/time_step"};
        if (ranks) s.emplace_back("parallel/migrate");
        s.emplace_back("neighbour/cell_list");
        if (!scene::damping_zones(d).empty()) s.emplace_back("waves/damping_zone");  // damps u^n, before gravity
        s.emplace_back("mps/prediction");
        if (scene::has_moving_solids(d)) s.push_back("motion/prescribed");
        if (ranks) s.emplace_back("parallel/refresh_predicted");
        s.emplace_back("mps/collision");
        if (ranks) s.emplace_back("parallel/refresh_collided");
        s.emplace_back("mps/number_density");
        if (ranks) s.emplace_back("parallel/refresh_density");
        s.emplace_back("mps/free_surface");
        if (ranks)
          for (const char* n : {"parallel/refresh_surface", "mps/pressure_poisson_distributed", "parallel/refresh_pressure"})
            s.emplace_back(n);
        else
          s.emplace_back("mps/pressure_poisson");
        s.emplace_back("mps/pressure_gradient");
        // Floes (paper §4.4, Fig. 6): pressure force from this step's pressure, taken before the
        // correction moves the fluid (the conservative form's pairs are the gradient's, at the
        // same positions); then the DEM sub-cycle moves them; their particles are the moving
        // boundary of the next step.
        const bool floes = !scene::floes(d).empty();
        const bool structures = !scene::structures(d).empty();
        if (floes || structures) s.emplace_back("couple/pressure_force");
        s.emplace_back("mps/correction");
        if (ranks) s.emplace_back("parallel/refresh_corrected");
        if (floes)
          for (const char* n : {"dem/contact_search", "dem/subcycle"}) s.emplace_back(n);
        if (structures) s.emplace_back("couple/structure_loads");  // the water's and the floes' loads of this step
        return s;
      },
      "MPS fluid with fixed and prescribed-motion walls, and floes coupled to it");

  // Rigid floes without fluid (paper §4.2): no MPS task at all.
  r.set_pipeline(
      "dem",
      [](const engine::SceneDescription& d) {
        std::vector<std::string> s{"dem/frame_step"};
        if (scene::has_moving_solids(d)) s.emplace_back("motion/prescribed");  // a moving box, a towed floe
        for (const char* n : {"dem/contact_search", "dem/subcycle"}) s.emplace_back(n);
        if (!scene::structures(d).empty()) s.emplace_back("couple/structure_loads");
        return s;
      },
      "dry rigid floes and prescribed-motion solids: contact search, then the sub-cycle of contact forces and Newton-Euler");
}

const char* reference_scene() {
  return R"(name = "reference"
dimension = 3
spacing = 0.02
end_time = 0.1
[domain]
min = [-0.1, -0.1, -0.1]
max = [0.7, 0.3, 0.5]
[time]
max_velocity = 2.0
[[tank]]
label = "tank"
min = [0.0, 0.0, 0.0]
max = [0.6, 0.2, 0.4]
material = "wall"
[[fluid_block]]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.2]
[[solid_box]]
label = "gate"
min = [0.2, 0.0, 0.0]
max = [0.24, 0.2, 0.3]
velocity = [0.0, 0.0, 0.4]
material = "wall"
[[floe]]
label = "B1"
size = [0.08, 0.08, 0.06]
centre = [0.4, 0.1, 0.04]
density = 900.0
material = "ice"
[material.wall]
youngs_modulus = 1.0e9
poisson_ratio = 0.37
friction = 0.4
damping_ratio = 0.05
[material.ice]
youngs_modulus = 3.3e9
poisson_ratio = 0.4
friction = 0.4
damping_ratio = 0.05
)";
}

}  // namespace systems
