rotorlab_library(common SOURCES src/json.cpp src/number_text.cpp)
# The programs' logging (spdlog, journald): a separate target, so that rt/, control/, plants/ and
# plugins/ never link spdlog through common.
rotorlab_library(logging SOURCES logging/logging.cpp PUBLIC_DEPS rotorlab::common PRIVATE_DEPS spdlog::spdlog PkgConfig::SYSTEMD)
rotorlab_unit_test(common_unit_tests SOURCES tests/result_test.cpp tests/json_test.cpp tests/logging_test.cpp DEPS rotorlab::common rotorlab::logging)
