# Open loop: a schedule of input steps (thesis §2.2, §2.4), header-only.
add_library(rotorlab_open_loop_law INTERFACE)
target_include_directories(rotorlab_open_loop_law INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
rotorlab_unit_test(open_loop_unit_tests SOURCES tests/input_schedule_test.cpp DEPS rotorlab_open_loop_law)
