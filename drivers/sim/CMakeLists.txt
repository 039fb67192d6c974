add_library(rotorlab_sim_core STATIC simulator.cpp sim_log_queue.cpp)
target_include_directories(rotorlab_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_sim_core PUBLIC rotorlab::plants rotorlab::config rotorlab::control rotorlab::rt rotorlab::common rotorlab_driver_common)
rotorlab_target_defaults(rotorlab_sim_core)

add_executable(rotorlab-sim main.cpp)
target_link_libraries(rotorlab-sim PRIVATE rotorlab_sim_core rotorlab::ipc rotorlab::rt rotorlab::common rotorlab::logging CLI11::CLI11 spdlog::spdlog)
rotorlab_target_defaults(rotorlab-sim)
install(TARGETS rotorlab-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

rotorlab_unit_test(sim_unit_tests SOURCES tests/simulator_test.cpp tests/sim_log_queue_test.cpp DEPS rotorlab_sim_core)
