# The quadrotor PID law as a static library (unit-tested in-process), the plugin as a thin shell.
add_library(rotorlab_quad_pid_law STATIC quad_pid_law.cpp)
target_include_directories(rotorlab_quad_pid_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_quad_pid_law PUBLIC rotorlab::plants)
rotorlab_target_defaults(rotorlab_quad_pid_law)

rotorlab_plugin(quad_pid SOURCES quad_pid_plugin.cpp DEPS rotorlab_quad_pid_law)

rotorlab_unit_test(quad_pid_unit_tests SOURCES tests/quad_pid_test.cpp DEPS rotorlab_quad_pid_law)
