rotorlab_library(daemon SOURCES src/plugin_host.cpp src/executive.cpp src/telemetry.cpp src/commands.cpp
  PUBLIC_DEPS rotorlab::common rotorlab::rt rotorlab::config rotorlab::plants rotorlab::plugin_api rotorlab::ipc
  PRIVATE_DEPS spdlog::spdlog ${CMAKE_DL_LIBS})

add_executable(rotorlabd src/main.cpp)
target_link_libraries(rotorlabd PRIVATE rotorlab::daemon CLI11::CLI11 spdlog::spdlog)
rotorlab_target_defaults(rotorlabd)
install(TARGETS rotorlabd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
