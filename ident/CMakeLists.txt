# System identification (docs/identification.md): recorded runs in, a plant's parameters out,
# by output-error with multiple shooting in Ceres Solver (automatic derivatives through the plant's
# own templated model). Above plants and config, below tools.
find_package(Ceres REQUIRED)
rotorlab_library(ident SOURCES src/residual_tests.cpp src/recording.cpp src/estimator.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::config rotorlab::plants rotorlab::mcap
  PRIVATE_DEPS Ceres::ceres)
rotorlab_unit_test(ident_unit_tests SOURCES tests/residual_tests_test.cpp tests/estimator_test.cpp DEPS rotorlab::ident)
if(TARGET ident_unit_tests)
  target_compile_definitions(ident_unit_tests PRIVATE ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
