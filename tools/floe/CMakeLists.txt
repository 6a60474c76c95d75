add_executable(floe main.cpp ensemble.cpp report.cpp)
# `floe report` runs the repository's python/floe_results (tools/floe/report.hpp).
set_source_files_properties(report.cpp PROPERTIES COMPILE_DEFINITIONS FLOE_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
target_link_libraries(floe PRIVATE floe_systems CLI11::CLI11)
target_include_directories(floe PRIVATE ${PROJECT_SOURCE_DIR})
# Put the binary at build/floe so the README's commands stay short.
set_target_properties(floe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(FLOE_MPI)
  # `mpirun -np N build-mpi/floe decompose SCENE`: the domain decomposition of a scene.
  target_sources(floe PRIVATE decompose.cpp)
  target_link_libraries(floe PRIVATE floe_systems_mpi floe_engine_mpi)
  target_compile_definitions(floe PRIVATE FLOE_MPI=1)
endif()
