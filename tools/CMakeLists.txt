add_executable(rotorlab src/main.cpp src/dds_client.cpp src/monitor.cpp src/status.cpp src/plant.cpp src/command.cpp src/design.cpp src/experiment.cpp src/plot.cpp src/record.cpp src/events.cpp)
target_include_directories(rotorlab PRIVATE src)
# plants/ for `rotorlab plant` (issue 3), beyond design.md §2's ipc/config/common for tools/.
# and daemon/'s plugin loader for `rotorlab design` (it configures the plugin as rotorlabd does).
target_link_libraries(rotorlab PRIVATE rotorlab::ipc rotorlab::config rotorlab::plants rotorlab::daemon rotorlab::common CLI11::CLI11)
rotorlab_target_defaults(rotorlab)
install(TARGETS rotorlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
