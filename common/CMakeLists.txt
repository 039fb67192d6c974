rotorlab_library(common SOURCES src/json.cpp)
rotorlab_unit_test(common_unit_tests SOURCES tests/result_test.cpp tests/json_test.cpp DEPS rotorlab::common)
