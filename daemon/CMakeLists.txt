# The stateless command checks, alone: the fuzz targets build them without DDS or iceoryx.
rotorlab_library(command_validation SOURCES src/command_validation.cpp PUBLIC_DEPS rotorlab::config rotorlab::common)
rotorlab_library(daemon SOURCES src/plugin_host.cpp src/executive.cpp src/telemetry.cpp src/commands.cpp src/service.cpp src/check.cpp src/event_log.cpp src/safety_supervisor.cpp src/local_commands.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::rt rotorlab::config rotorlab::command_validation rotorlab::plants rotorlab::plugin_api rotorlab::ipc
  PRIVATE_DEPS rotorlab::logging spdlog::spdlog PkgConfig::SYSTEMD nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

add_executable(rotorlabd src/main.cpp)
target_link_libraries(rotorlabd PRIVATE rotorlab::daemon rotorlab::logging CLI11::CLI11 spdlog::spdlog)
rotorlab_target_defaults(rotorlabd)
install(TARGETS rotorlabd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

rotorlab_unit_test(daemon_unit_tests SOURCES tests/plugin_host_test.cpp tests/safety_supervisor_test.cpp tests/command_validation_test.cpp DEPS rotorlab::daemon)
if(TARGET daemon_unit_tests)
  target_compile_definitions(daemon_unit_tests PRIVATE ROTORLAB_PLUGIN_DIR="${ROTORLAB_PLUGIN_OUTPUT_DIR}")
  add_dependencies(daemon_unit_tests rotorlab_plugin_trms_pid rotorlab_plugin_pid_c)
endif()
