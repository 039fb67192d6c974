rotorlab_library(config SOURCES src/deployment.cpp src/scenario.cpp src/section.cpp PUBLIC_DEPS rotorlab::common PRIVATE_DEPS tomlplusplus::tomlplusplus)
rotorlab_unit_test(config_unit_tests SOURCES tests/deployment_test.cpp tests/scenario_test.cpp DEPS rotorlab::config)
target_compile_definitions(config_unit_tests PRIVATE ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
