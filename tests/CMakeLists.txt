# One doctest executable per folder; ctest lists every case (doctest_discover_tests).
include(${doctest_DIR}/doctest.cmake)

add_library(floe_test_support STATIC support/main.cpp support/scene_runner.cpp support/system_fixture.cpp)
target_link_libraries(floe_test_support PUBLIC floe_systems doctest::doctest)
target_include_directories(floe_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(floe_test_support PUBLIC
  FLOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FLOE_EXE="$<TARGET_FILE:floe>")

function(floe_add_test_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE floe_test_support)
  add_dependencies(${name} floe)
  doctest_discover_tests(${name} PROPERTIES TIMEOUT 900)
endfunction()

floe_add_test_suite(test_engine
  engine/test_particle_store.cpp
  engine/test_step_graph.cpp
  engine/test_scene_config.cpp
  engine/test_output.cpp
  engine/test_motion_history.cpp)
floe_add_test_suite(test_systems
  systems/test_mps_operators.cpp
  systems/test_collision.cpp
  systems/test_aggregation_amg.cpp
  systems/test_rigid_integrate.cpp
  systems/test_scene_primitives.cpp
  systems/test_dem_contact.cpp
  systems/test_pressure_force.cpp
  systems/test_observers.cpp
  systems/test_prescribed_motion.cpp
  systems/test_waves.cpp)
floe_add_test_suite(test_cli
  cli/test_scene_errors.cpp
  cli/test_tools.cpp
  cli/test_run_output.cpp
  cli/test_checkpoint.cpp
  cli/test_ensemble.cpp
  cli/test_scene_docs.cpp
  cli/test_careless_user.cpp)
floe_add_test_suite(test_physics
  physics/test_threads.cpp
  physics/test_hydrostatic.cpp
  physics/test_dam_break.cpp
  physics/test_dem_scenes.cpp
  physics/test_float.cpp
  physics/test_floe_shapes.cpp
  physics/test_action_reaction.cpp
  physics/test_paper_cases.cpp
  physics/test_convergence.cpp
  physics/test_waves.cpp
  physics/test_structures.cpp)
floe_add_test_suite(test_stability
  stability/test_stability.cpp)

# The Python package floe_results (python/) against real runs. Debian's python3, which has the
# numpy, pandas and h5py that tools/install_deps.sh installs (another python3 on PATH may not).
find_program(FLOE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FLOE_SYSTEM_PYTHON)
  set(floe_results_env "FLOE=$<TARGET_FILE:floe>;FLOE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
  add_test(NAME Python.floe_results
           COMMAND ${FLOE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_floe_results.py -v)
  set_tests_properties(Python.floe_results PROPERTIES TIMEOUT 600 ENVIRONMENT "${floe_results_env}")
  # `floe report` on a run of each kind, every page opened by headless Chromium where it is
  # installed (tools/install_deps.sh --browser; .ci/run requires it with FLOE_REQUIRE_BROWSER=1).
  add_test(NAME Python.floe_report COMMAND ${FLOE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_report.py -v)
  set_tests_properties(Python.floe_report PROPERTIES TIMEOUT 600 ENVIRONMENT "${floe_results_env}")
else()
  message(STATUS "no /usr/bin/python3: the floe_results tests are not registered")
endif()

if(FLOE_MPI)
  # Run under mpiexec on 1, 2 and 4 ranks (oversubscribed on a 2-core machine; as root OpenMPI
  # needs its allow-run-as-root switches).
  add_executable(test_mpi mpi/main.cpp mpi/test_hypre_ppe.cpp mpi/test_particle_exchange.cpp mpi/test_distributed_run.cpp)
  target_link_libraries(test_mpi PRIVATE floe_systems_mpi floe_engine_mpi doctest::doctest)
  target_include_directories(test_mpi PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(test_mpi PRIVATE FLOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  foreach(np 1 2 4)
    add_test(NAME Mpi.np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe --allow-run-as-root
                     $<TARGET_FILE:test_mpi>)
    set_tests_properties(Mpi.np${np} PROPERTIES LABELS mpi TIMEOUT 600
                         ENVIRONMENT "OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
  # The command line of the MPI build: `floe decompose`, `floe run` and `floe resume` on 2 ranks.
  set(mpi_env "OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  add_test(NAME Mpi.decompose_np2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                   $<TARGET_FILE:floe> decompose ${PROJECT_SOURCE_DIR}/scenes/hydrostatic_3d.toml --threads 1)
  set_tests_properties(Mpi.decompose_np2 PROPERTIES LABELS mpi TIMEOUT 120 ENVIRONMENT "${mpi_env}"
                       PASS_REGULAR_EXPRESSION "total [0-9]+ particles, [0-9]+ ghosts")
  add_test(NAME Mpi.run_np2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                   $<TARGET_FILE:floe> run ${PROJECT_SOURCE_DIR}/scenes/hydrostatic_3d.toml --set spacing=0.01
                   --set end_time=0.02 --set output.snapshots=false --out mpi_run_np2 --overwrite --threads 1)
  set_tests_properties(Mpi.run_np2 PROPERTIES LABELS mpi TIMEOUT 300 ENVIRONMENT "${mpi_env}"
                       PASS_REGULAR_EXPRESSION "done: [0-9]+ steps")
  # The run above wrote a checkpoint per rank (the default: every end_time / 10): `floe resume`
  # continues it on 2 ranks; on 1 or 4 it is refused, naming how many it needs.
  add_test(NAME Mpi.resume_np2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe --allow-run-as-root
                   $<TARGET_FILE:floe> resume mpi_run_np2 --end-time 0.03 --threads 1)
  set_tests_properties(Mpi.resume_np2 PROPERTIES LABELS mpi TIMEOUT 300 ENVIRONMENT "${mpi_env}" DEPENDS Mpi.run_np2
                       PASS_REGULAR_EXPRESSION "done: [0-9]+ steps")
  add_test(NAME Mpi.resume_np1_refused COMMAND $<TARGET_FILE:floe> resume mpi_run_np2 --end-time 0.04)
  set_tests_properties(Mpi.resume_np1_refused PROPERTIES LABELS mpi TIMEOUT 120 ENVIRONMENT "${mpi_env}"
                       DEPENDS Mpi.resume_np2 PASS_REGULAR_EXPRESSION "a run on 2 ranks.*mpirun -np 2 floe resume")
  add_test(NAME Mpi.resume_np4_refused
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 4 --oversubscribe --allow-run-as-root
                   $<TARGET_FILE:floe> resume mpi_run_np2 --end-time 0.04)
  set_tests_properties(Mpi.resume_np4_refused PROPERTIES LABELS mpi TIMEOUT 120 ENVIRONMENT "${mpi_env}"
                       DEPENDS Mpi.resume_np2 PASS_REGULAR_EXPRESSION "written by a run on 2 rank\\(s\\); this one has 4")
  if(FLOE_SYSTEM_PYTHON)  # floe_results joins the ranks' snapshot files
    add_test(NAME Mpi.floe_results_np2
             COMMAND ${FLOE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_floe_results.py -v -k OnTwoRanks)
    set_tests_properties(Mpi.floe_results_np2 PROPERTIES LABELS mpi TIMEOUT 300
                         ENVIRONMENT "${mpi_env};${floe_results_env};FLOE_MPIEXEC=${MPIEXEC_EXECUTABLE}")
  endif()
  if(FLOE_SYSTEM_PYTHON)
    add_test(NAME Mpi.floe_report_np2
             COMMAND ${FLOE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_report.py -v -k test_run_on_two_ranks)
    set_tests_properties(Mpi.floe_report_np2 PROPERTIES LABELS mpi TIMEOUT 300
                         ENVIRONMENT "${mpi_env};${floe_results_env};FLOE_MPIEXEC=${MPIEXEC_EXECUTABLE}")
  endif()
  add_test(NAME Mpi.interrupt_resume_np2
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/interrupt_resume.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:floe>
                   ${CMAKE_CURRENT_SOURCE_DIR}/mpi/scenes/floe_lands_3d.toml)
  set_tests_properties(Mpi.interrupt_resume_np2 PROPERTIES LABELS mpi TIMEOUT 300 ENVIRONMENT "${mpi_env}"
                       PASS_REGULAR_EXPRESSION "resumed: the same digits" FAIL_REGULAR_EXPRESSION "FAIL:")
endif()
