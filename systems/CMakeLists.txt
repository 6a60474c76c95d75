# All physics lives here. One line per system source, matching one line in register_builtin.cpp.
add_library(floe_systems STATIC
  register_builtin.cpp
  neighbour/cell_list.cpp
  mps/time_step.cpp
  mps/prediction.cpp
  mps/collision.cpp
  mps/number_density.cpp
  mps/free_surface.cpp
  mps/pressure_poisson.cpp
  common/aggregation_amg.cpp
  mps/pressure_gradient.cpp
  mps/correction.cpp
  motion/prescribed.cpp
  dem/rigid_integrate.cpp
  common/material.cpp
  common/wall_normals.cpp
  dem/frame_step.cpp
  dem/contact_search.cpp
  dem/contact_force.cpp
  dem/subcycle.cpp
  couple/pressure_force.cpp
  couple/structure_loads.cpp
  observe/probe_pressure.cpp
  observe/surge_front.cpp
  observe/water_level.cpp
  observe/volume_error.cpp
  observe/rebound_ratio.cpp
  observe/contact_time.cpp
  observe/slide_accel.cpp
  observe/drift.cpp
  observe/energy_gain.cpp
  observe/draft.cpp
  observe/max_displacement.cpp
  observe/front_arrival.cpp
  observe/fluid_energy.cpp
  observe/surface_profile.cpp
  observe/reflection.cpp
  observe/floe_motion.cpp
  observe/structure_load.cpp
  scene/fluid_block.cpp
  scene/tank.cpp
  scene/solid_box.cpp
  scene/structure.cpp
  scene/floe.cpp
  scene/wavemaker.cpp
  scene/damping_zone.cpp
  waves/wave_theory.cpp
  waves/damping_zone.cpp
  shapes/cuboid.cpp
  shapes/cylinder.cpp
)
add_library(floe::systems ALIAS floe_systems)
target_link_libraries(floe_systems PUBLIC floe_engine)

if(FLOE_MPI)
  # The distributed pressure solve (hypre PCG + BoomerAMG over MPI ranks) and the systems of a
  # run on several ranks (migration, halo refreshes), registered by parallel/register_parallel.cpp.
  add_library(floe_systems_mpi STATIC common/hypre_pcg.cpp mps/pressure_poisson_distributed.cpp
              parallel/migrate.cpp parallel/register_parallel.cpp)
  target_include_directories(floe_systems_mpi PUBLIC ${HYPRE_INCLUDE_DIR})
  target_link_libraries(floe_systems_mpi PUBLIC floe_systems floe_engine_mpi MPI::MPI_CXX ${HYPRE_LIBRARY})
endif()
