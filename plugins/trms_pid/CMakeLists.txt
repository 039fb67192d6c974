# The control law as a static library (unit-tested in-process), the plugin as a thin shell.
add_library(rotorlab_trms_pid_law STATIC trms_pid_law.cpp)
target_include_directories(rotorlab_trms_pid_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_trms_pid_law PUBLIC rotorlab::control rotorlab::plants)
rotorlab_target_defaults(rotorlab_trms_pid_law)

rotorlab_plugin(trms_pid SOURCES trms_pid_plugin.cpp DEPS rotorlab_trms_pid_law)

rotorlab_unit_test(trms_pid_unit_tests SOURCES tests/trms_pid_test.cpp DEPS rotorlab_trms_pid_law)
