# The offline preflight of controller plugins (docs/sdk.md): a library (the check, the linear
# certificate, the report) and the rotorlab-preflight executable that runs it with the RT-path
# counters; `rotorlab controller check` starts that executable.
rotorlab_library(preflight SOURCES src/preflight.cpp src/certificate.cpp src/report.cpp src/process.cpp
  PUBLIC_DEPS rotorlab::common
  PRIVATE_DEPS rotorlab::protocol rotorlab::plugin_host rotorlab::plants rotorlab::control rotorlab::config rotorlab::rt rotorlab_sim_core ${CMAKE_DL_LIBS} Threads::Threads)
target_include_directories(rotorlab_preflight PRIVATE src)

add_executable(rotorlab-preflight src/main.cpp src/rt_path_guard.cpp)
target_include_directories(rotorlab-preflight PRIVATE src)
target_link_libraries(rotorlab-preflight PRIVATE rotorlab::preflight rotorlab::rt CLI11::CLI11 ${CMAKE_DL_LIBS})
rotorlab_target_defaults(rotorlab-preflight)
install(TARGETS rotorlab-preflight RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

rotorlab_unit_test(preflight_unit_tests SOURCES tests/certificate_test.cpp tests/params_test.cpp DEPS rotorlab::preflight rotorlab::control)
if(TARGET preflight_unit_tests)
  target_include_directories(preflight_unit_tests PRIVATE src)
endif()
