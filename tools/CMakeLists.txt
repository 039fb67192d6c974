add_subdirectory(web)

add_executable(rotorlab src/main.cpp src/dds_client.cpp src/monitor.cpp src/status.cpp src/plant.cpp src/command.cpp src/design.cpp src/experiment.cpp src/campaign.cpp src/replay.cpp src/plot.cpp src/record.cpp src/events.cpp src/web_bridge.cpp src/mcap_recording.cpp src/controller.cpp src/scaffold.cpp src/identify.cpp)
target_include_directories(rotorlab PRIVATE src)
# The CLI sits beside the daemon, never above it: the protocol for commands, the plugin host for
# `rotorlab design` and `experiment --check` (they configure plugins as rotorlabd does), plants/
# for `rotorlab plant`.
target_link_libraries(rotorlab PRIVATE rotorlab::ipc rotorlab::config rotorlab::protocol rotorlab::plugin_host rotorlab::stack rotorlab::engine rotorlab::plants rotorlab::common rotorlab::web rotorlab::preflight rotorlab::ident rotorlab::mcap nlohmann_json::nlohmann_json CLI11::CLI11 OpenSSL::Crypto)
rotorlab_target_defaults(rotorlab)
add_dependencies(rotorlab rotorlab-preflight)  # `rotorlab controller check` runs it from beside this program
install(TARGETS rotorlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ground station's page, served by `rotorlab web` (docs/monitoring.md).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rotorlab/web
        FILES_MATCHING PATTERN "*.html" PATTERN "*.js" PATTERN "*.css" PATTERN "*.svg"
        PATTERN "node_modules" EXCLUDE PATTERN "tests" EXCLUDE)
target_compile_definitions(rotorlab PRIVATE ROTORLAB_WEB_SOURCE_DIR="${CMAKE_SOURCE_DIR}/web"
                                            ROTORLAB_WEB_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rotorlab/web")
