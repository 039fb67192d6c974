rotorlab_library(control SOURCES src/excitation.cpp src/pid.cpp src/state_space.cpp src/riccati.cpp src/step_metrics.cpp src/fuzzy.cpp src/hinf.cpp src/validity.cpp
  PUBLIC_DEPS rotorlab::common Eigen3::Eigen
  # SLICOT has no CMake package (docs/architecture.md §8): the Fortran libraries by name.
  PRIVATE_DEPS slicot lapack blas gfortran)
rotorlab_unit_test(control_unit_tests SOURCES tests/excitation_test.cpp tests/pid_test.cpp tests/integrator_test.cpp tests/state_space_test.cpp tests/riccati_test.cpp tests/step_metrics_test.cpp tests/fuzzy_test.cpp tests/hinf_test.cpp tests/validity_test.cpp
  DEPS rotorlab::control)

# The `reference` tier: Octave reruns the script that produced the unit tests' reference values.
if(ROTORLAB_BUILD_TESTS)
  add_executable(control_reference_tests tests/reference_test.cpp)
  target_include_directories(control_reference_tests PRIVATE tests)
  target_link_libraries(control_reference_tests PRIVATE rotorlab::control GTest::gtest_main)
  target_compile_definitions(control_reference_tests PRIVATE ROTORLAB_REFERENCE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tests/reference/riccati_reference.m")
  rotorlab_target_defaults(control_reference_tests)
  set_target_properties(control_reference_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME control_reference COMMAND control_reference_tests)
  set_tests_properties(control_reference PROPERTIES LABELS reference TIMEOUT 120)
  rotorlab_report_skips(control_reference)
endif()
