add_executable(floe main.cpp)
target_link_libraries(floe PRIVATE floe_systems CLI11::CLI11)
# Put the binary at build/floe so the README's commands stay short.
set_target_properties(floe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
