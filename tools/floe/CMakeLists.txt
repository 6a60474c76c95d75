add_executable(floe main.cpp ensemble.cpp)
target_link_libraries(floe PRIVATE floe_systems CLI11::CLI11)
target_include_directories(floe PRIVATE ${PROJECT_SOURCE_DIR})
# Put the binary at build/floe so the README's commands stay short.
set_target_properties(floe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
