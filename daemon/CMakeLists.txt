# rotorlabd (docs/architecture.md): units with one job each, the Executive wiring them.
rotorlab_library(daemon SOURCES
    src/swap_engine.cpp src/control_loop.cpp src/request_port.cpp src/controller_store.cpp src/excitation_schedule.cpp
    src/command_service.cpp src/command_listener.cpp src/local_commands.cpp
    src/telemetry_publisher.cpp src/service_supervisor.cpp src/service.cpp
    src/event_log.cpp src/safety_supervisor.cpp src/swap_preflight.cpp src/loop_core.cpp src/executive.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::rt rotorlab::config rotorlab::protocol rotorlab::plugin_host rotorlab::plants rotorlab::plugin_api rotorlab::ipc
  PRIVATE_DEPS rotorlab::preflight rotorlab::logging spdlog::spdlog PkgConfig::SYSTEMD nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

add_executable(rotorlabd src/main.cpp)
target_link_libraries(rotorlabd PRIVATE rotorlab::daemon rotorlab::logging CLI11::CLI11 spdlog::spdlog)
rotorlab_target_defaults(rotorlabd)
install(TARGETS rotorlabd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

rotorlab_unit_test(daemon_unit_tests SOURCES tests/excitation_schedule_test.cpp tests/safety_supervisor_test.cpp tests/swap_preflight_test.cpp tests/state_pacer_test.cpp DEPS rotorlab::daemon rotorlab::preflight)
