# The scene-loader fuzzer (FLOE_FUZZ=ON, clang): see README.md here.
add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE floe_systems floe_settings)
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR})
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)

# The resume fuzzer: a run folder with one file damaged, resumed (see README.md here).
add_executable(fuzz_resume fuzz_resume.cpp)
target_link_libraries(fuzz_resume PRIVATE floe_systems floe_settings)
target_include_directories(fuzz_resume PRIVATE ${PROJECT_SOURCE_DIR})
target_link_options(fuzz_resume PRIVATE -fsanitize=fuzzer)
