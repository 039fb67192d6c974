rotorlab_library(rt SOURCES src/periodic_timer.cpp src/rt_setup.cpp PUBLIC_DEPS rotorlab::common Threads::Threads)
rotorlab_unit_test(rt_unit_tests SOURCES tests/spsc_ring_test.cpp tests/periodic_timer_test.cpp DEPS rotorlab::rt)
