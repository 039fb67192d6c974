# Benchmarks (bench/, docs/performance.md): each figure is a ratio against a reference run on the
# same machine in the same run. `make bench` runs them; ctest does not (tests never time).
add_executable(bench_plant_step plant_step.cpp)
target_link_libraries(bench_plant_step PRIVATE rotorlab::plants benchmark::benchmark)
rotorlab_target_defaults(bench_plant_step)
set_target_properties(bench_plant_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(rotorlab-bench-pingpong iox_pingpong.cpp)
target_link_libraries(rotorlab-bench-pingpong PRIVATE rotorlab::ipc rotorlab::rt rotorlab::common CLI11::CLI11)
rotorlab_target_defaults(rotorlab-bench-pingpong)
set_target_properties(rotorlab-bench-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(rotorlab-bench-state-latency state_latency.cpp)
target_link_libraries(rotorlab-bench-state-latency PRIVATE rotorlab::ipc rotorlab::common CLI11::CLI11)
rotorlab_target_defaults(rotorlab-bench-state-latency)
set_target_properties(rotorlab-bench-state-latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(bench_plugin_update plugin_update.cpp)
target_link_libraries(bench_plugin_update PRIVATE rotorlab_lqg_law rotorlab_trms_pid_law rotorlab_flc_law rotorlab_lmn_law benchmark::benchmark)
rotorlab_target_defaults(bench_plugin_update)
set_target_properties(bench_plugin_update PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(bench_type_reduction type_reduction.cpp)
target_link_libraries(bench_type_reduction PRIVATE rotorlab::control benchmark::benchmark)
rotorlab_target_defaults(bench_type_reduction)
set_target_properties(bench_type_reduction PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# The JSON writer against nlohmann::json on the State line (issue 24; docs/performance.md "JSON").
add_executable(bench_json_writer json_writer.cpp)
target_link_libraries(bench_json_writer PRIVATE rotorlab::common nlohmann_json::nlohmann_json benchmark::benchmark)
rotorlab_target_defaults(bench_json_writer)
set_target_properties(bench_json_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
