# Google Benchmark executables (not tests). Results and the machine: bench/README.md.
foreach(b bench_systems bench_scene_step bench_graph_overhead bench_dem_contact bench_flow)
  add_executable(${b} ${b}.cpp)
  target_link_libraries(${b} PRIVATE floe_systems benchmark::benchmark)
  target_compile_definitions(${b} PRIVATE FLOE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
