rotorlab_library(rt SOURCES src/periodic_timer.cpp src/rt_setup.cpp src/crash_guard.cpp PUBLIC_DEPS rotorlab::common Threads::Threads)
rotorlab_unit_test(rt_unit_tests
  SOURCES tests/spsc_ring_test.cpp tests/periodic_timer_test.cpp tests/latency_histogram_test.cpp tests/mailbox_test.cpp tests/rt_setup_test.cpp tests/crash_guard_test.cpp
  DEPS rotorlab::rt)

# The lock-free primitives the RT thread shares with other threads, under ThreadSanitizer in every
# build (issue 4): the telemetry ring, the command mailbox, the histograms. Header-only, so only
# this binary needs instrumenting.
if(ROTORLAB_BUILD_TESTS AND NOT ROTORLAB_ASAN)
  add_executable(rt_tsan_tests tests/spsc_ring_test.cpp tests/mailbox_test.cpp tests/latency_histogram_test.cpp)
  target_include_directories(rt_tsan_tests PRIVATE include)
  target_link_libraries(rt_tsan_tests PRIVATE rotorlab::common Threads::Threads GTest::gtest_main)
  rotorlab_target_defaults(rt_tsan_tests)
  target_compile_options(rt_tsan_tests PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(rt_tsan_tests PRIVATE -fsanitize=thread)
  set_target_properties(rt_tsan_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME rt_tsan_tests COMMAND rt_tsan_tests)
  set_tests_properties(rt_tsan_tests PROPERTIES LABELS "unit;tsan" TIMEOUT 300 ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
  rotorlab_report_skips(rt_tsan_tests)
endif()
