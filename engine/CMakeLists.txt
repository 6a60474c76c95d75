# The engine: store, access declarations, graph builder, scene loader, I/O, profiling.
# It knows nothing of MPS or DEM (nothing here includes a file from systems/).
add_library(floe_engine STATIC
  scene/config.cpp
  scene/scene.cpp
  store/particle_store.cpp
  store/motion_history.cpp
  system/system.cpp
  parallel/communicator.cpp
  registry/registry.cpp
  graph/step_graph.cpp
  profile/profiler.cpp
  io/snapshot_writer.cpp
  io/body_writer.cpp
  io/csv_writer.cpp
  io/write_check.cpp
  io/output_folder.cpp
  io/output_manifest.cpp
  io/checkpoint.cpp
  io/summary_reader.cpp
  io/summary_writer.cpp
  run/run_files.cpp
  run/simulation.cpp
  run/simulation_checkpoint.cpp
  ensemble/ensemble_spec.cpp
  core/provenance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp
)
# The commit the build comes from, for summary.json: written at every build, rewritten only when
# it changed (cmake/write_commit.cmake).
add_custom_target(floe_build_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.cpp
  COMMENT "floe: the build's commit")
add_library(floe::engine ALIAS floe_engine)
add_dependencies(floe_engine floe_build_commit)
target_include_directories(floe_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(floe_engine
  PUBLIC TBB::tbb Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus HDF5::HDF5 floe_settings)
# Checkpoints resume only in the version that wrote them.
set_source_files_properties(io/checkpoint.cpp PROPERTIES COMPILE_DEFINITIONS FLOE_VERSION="${PROJECT_VERSION}")

if(FLOE_MPI)
  # Domain decomposition of the store over MPI ranks (slabs, halos, migration).
  add_library(floe_engine_mpi STATIC parallel/particle_exchange.cpp parallel/decomposition.cpp)
  target_link_libraries(floe_engine_mpi PUBLIC floe_engine MPI::MPI_CXX)
endif()
