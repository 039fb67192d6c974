rotorlab_library(control SOURCES src/pid.cpp PUBLIC_DEPS rotorlab::common Eigen3::Eigen)
rotorlab_unit_test(control_unit_tests SOURCES tests/pid_test.cpp tests/integrator_test.cpp DEPS rotorlab::control)
