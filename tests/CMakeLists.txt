# Test tiers beyond the unit tests that live next to their code: integration (real RouDi, real
# processes, real DDS). One RouDi serves all integration tests (a ctest fixture that reuses a
# running one, never both: docs/architecture.md §8); each test uses its own rig name and DDS domain.
add_library(rotorlab_testing INTERFACE)
target_include_directories(rotorlab_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Tests derive their deployments by key (config/variant.hpp), never by editing text.
target_link_libraries(rotorlab_testing INTERFACE rotorlab::common rotorlab::config rotorlab::stack)

add_test(NAME roudi_start COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/roudi_fixture.sh start)
add_test(NAME roudi_stop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/roudi_fixture.sh stop)
set_tests_properties(roudi_start PROPERTIES FIXTURES_SETUP roudi LABELS integration)
set_tests_properties(roudi_stop PROPERTIES FIXTURES_CLEANUP roudi LABELS integration)

function(rotorlab_integration_test name)
  cmake_parse_arguments(ARG "NO_ROUDI" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rotorlab_testing ${ARG_DEPS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ROTORLAB_BIN_DIR="${CMAKE_BINARY_DIR}/bin" ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rotorlab_target_defaults(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 240)
  if(NOT ARG_NO_ROUDI)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED roudi)
  endif()
  add_dependencies(${name} rotorlabd rotorlab-sim rotorlab-comedi rotorlab rotorlab_plugin_trms_pid rotorlab_plugin_pid_c rotorlab_plugin_lqg rotorlab_plugin_quad_pid
    rotorlab_plugin_flc_t1 rotorlab_plugin_flc_it2 rotorlab_plugin_lmn_hinf)
endfunction()

rotorlab_integration_test(integration_walking_skeleton SOURCES integration/walking_skeleton_test.cpp DEPS rotorlab::ipc rotorlab::config)
rotorlab_integration_test(integration_lockstep SOURCES integration/lockstep_test.cpp DEPS rotorlab::config)
rotorlab_integration_test(integration_plant_cli NO_ROUDI SOURCES integration/plant_cli_test.cpp)

# Proof of RT safety: the executive in-process under the malloc/mutex guard, once per timing mode
# (one iceoryx runtime per process).
add_executable(rt_safety_tests rt_safety/rt_safety_test.cpp support/malloc_guard.cpp)
target_link_libraries(rt_safety_tests PRIVATE rotorlab_testing rotorlab::daemon rotorlab::config rotorlab::plants GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(rt_safety_tests PRIVATE ROTORLAB_BIN_DIR="${CMAKE_BINARY_DIR}/bin" ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rotorlab_target_defaults(rt_safety_tests)
set_target_properties(rt_safety_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(rt_safety_tests rotorlab-sim rotorlab_plugin_trms_pid rotorlab_plugin_pid_c rotorlab_plugin_lqg rotorlab_plugin_flc_t1 rotorlab_plugin_flc_it2
                 rotorlab_plugin_lmn_hinf rotorlab_plugin_quad_pid)
foreach(mode Timer Lockstep)
  add_test(NAME rt_safety_${mode} COMMAND rt_safety_tests --gtest_filter=MallocGuard.*:RtSafety.${mode}*)
  set_tests_properties(rt_safety_${mode} PROPERTIES FIXTURES_REQUIRED roudi LABELS "integration;rt_safety" TIMEOUT 120)
endforeach()
# Every other shipped controller under the same guard, in lockstep on its own deployment.
foreach(controller PidC Lqg FlcT1 FlcIt2 LmnHinf QuadPid OpenLoop)
  add_test(NAME rt_safety_shipped_${controller} COMMAND rt_safety_tests --gtest_filter=RtSafetyShipped.${controller})
  set_tests_properties(rt_safety_shipped_${controller} PROPERTIES FIXTURES_REQUIRED roudi LABELS "integration;rt_safety" TIMEOUT 120)
endforeach()
rotorlab_integration_test(integration_rt_setup SOURCES integration/rt_setup_test.cpp)
rotorlab_integration_test(integration_timing_modes SOURCES integration/timing_modes_test.cpp DEPS rotorlab::ipc rotorlab::protocol)

# Test plugins (tests/plugins/test_plugins.cpp built once per kind) in <build>/tests/plugins; the
# hot-swap tests copy them next to the real plugins in a scratch plugin directory.
set(ROTORLAB_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/tests/plugins)
set(rotorlab_test_plugins)
foreach(kind probe probe_v2 bad_abi bad_dims bad_config bad_nan bad_slow bad_throw bad_abort bad_segv bad_hang bad_rt no_symbol)
  add_library(rotorlab_test_plugin_${kind} MODULE plugins/test_plugins.cpp)
  string(REPLACE "_v2" "" base_kind ${kind})
  target_compile_definitions(rotorlab_test_plugin_${kind} PRIVATE TEST_PLUGIN_KIND_${base_kind}=1
                             TEST_PLUGIN_VERSION="$<IF:$<STREQUAL:${kind},probe_v2>,2,1>")
  target_link_libraries(rotorlab_test_plugin_${kind} PRIVATE rotorlab::plugin_api)
  set_target_properties(rotorlab_test_plugin_${kind} PROPERTIES OUTPUT_NAME rotorlab_${kind} LIBRARY_OUTPUT_DIRECTORY ${ROTORLAB_TEST_PLUGIN_DIR}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  rotorlab_target_defaults(rotorlab_test_plugin_${kind})
  list(APPEND rotorlab_test_plugins rotorlab_test_plugin_${kind})
endforeach()

# The RT-safety proof's positive control runs the bad_rt test plugin (above).
target_compile_definitions(rt_safety_tests PRIVATE ROTORLAB_TEST_PLUGIN_DIR="${ROTORLAB_TEST_PLUGIN_DIR}")
add_dependencies(rt_safety_tests rotorlab_test_plugin_bad_rt rotorlab_plugin_trms_pid)
add_test(NAME rt_safety_positive_control COMMAND rt_safety_tests --gtest_filter=RtSafetyPositiveControl.*)
set_tests_properties(rt_safety_positive_control PROPERTIES FIXTURES_REQUIRED roudi LABELS "integration;rt_safety" TIMEOUT 120)

# The swap engine's unit tests (daemon/tests/), here because they load the test plugins above.
rotorlab_unit_test(swap_engine_unit_tests SOURCES ${PROJECT_SOURCE_DIR}/daemon/tests/swap_engine_test.cpp support/malloc_guard.cpp
                   DEPS rotorlab::daemon ${CMAKE_DL_LIBS})
target_include_directories(swap_engine_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(swap_engine_unit_tests PRIVATE ROTORLAB_TEST_PLUGIN_DIR="${ROTORLAB_TEST_PLUGIN_DIR}" ROTORLAB_PLUGIN_DIR="${ROTORLAB_PLUGIN_OUTPUT_DIR}")
add_dependencies(swap_engine_unit_tests ${rotorlab_test_plugins} rotorlab_plugin_trms_pid)

add_executable(hot_swap_tests integration/hot_swap_test.cpp support/malloc_guard.cpp)
target_link_libraries(hot_swap_tests PRIVATE rotorlab_testing rotorlab::daemon rotorlab::config GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(hot_swap_tests PRIVATE ROTORLAB_BIN_DIR="${CMAKE_BINARY_DIR}/bin" ROTORLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           ROTORLAB_TEST_PLUGIN_DIR="${ROTORLAB_TEST_PLUGIN_DIR}")
rotorlab_target_defaults(hot_swap_tests)
set_target_properties(hot_swap_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(hot_swap_tests rotorlab-sim rotorlab_plugin_trms_pid rotorlab_plugin_pid_c rotorlab_plugin_lqg ${rotorlab_test_plugins})
foreach(test Lockstep Storm)
  add_test(NAME hot_swap_${test} COMMAND hot_swap_tests --gtest_filter=HotSwap.${test}*)
  set_tests_properties(hot_swap_${test} PROPERTIES FIXTURES_REQUIRED roudi LABELS "integration;hot_swap" TIMEOUT 180)
endforeach()
# The storm asserts request-to-commit latency in cycles, counted from its own thread: alone on the
# machine, so that another test's load (a browser, a compiler) does not preempt that thread
# between its cycle read and its request (seen once under ctest -j2: p99 3 cycles instead of 1).
set_tests_properties(hot_swap_Storm PROPERTIES RUN_SERIAL ON)
rotorlab_integration_test(integration_commands_cli SOURCES integration/commands_cli_test.cpp)
rotorlab_integration_test(integration_lqg_stack SOURCES integration/lqg_stack_test.cpp)
rotorlab_integration_test(integration_quad_stack SOURCES integration/quad_stack_test.cpp)
rotorlab_integration_test(integration_experiment SOURCES integration/experiment_test.cpp DEPS rotorlab::control)
# Shipped controllers calm on their rigs' sensor models (experiments/calm_*.toml), one entry each.
rotorlab_integration_test(integration_calm SOURCES integration/calm_test.cpp)
rotorlab_integration_test(integration_flc_stack SOURCES integration/flc_stack_test.cpp)
rotorlab_integration_test(integration_hinf_stack SOURCES integration/hinf_stack_test.cpp)
rotorlab_integration_test(integration_service SOURCES integration/service_test.cpp)
rotorlab_integration_test(integration_record SOURCES integration/record_test.cpp DEPS rotorlab::config)
rotorlab_integration_test(integration_monitoring SOURCES integration/monitoring_test.cpp DEPS rotorlab::config)

# Fault injection (issue 10): real processes killed, stopped, flooded, loaded; misbehaving test
# plugins. One ctest entry per group; the load tests run alone, so that their stress-ng does not
# load the other tests (and theirs do not load it).
rotorlab_integration_test(fault_tests SOURCES fault/fault_test.cpp DEPS rotorlab::ipc rotorlab::config rotorlab::protocol)
target_include_directories(fault_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fault)
target_compile_definitions(fault_tests PRIVATE ROTORLAB_TEST_PLUGIN_DIR="${ROTORLAB_TEST_PLUGIN_DIR}")
add_dependencies(fault_tests ${rotorlab_test_plugins})
set_tests_properties(fault_tests PROPERTIES ENVIRONMENT "GTEST_FILTER=Fault.*" LABELS "integration;fault" TIMEOUT 300)
add_test(NAME fault_load_tests COMMAND fault_tests --gtest_filter=FaultLoad.*)
set_tests_properties(fault_load_tests PROPERTIES FIXTURES_REQUIRED roudi RUN_SERIAL TRUE LABELS "integration;fault" TIMEOUT 900)
# Kills RouDi and starts its own: after the shared RouDi is stopped, alone (skips if a RouDi it
# did not start runs).
add_test(NAME fault_roudi_tests COMMAND fault_tests --gtest_filter=RoudiFault.*)
set_tests_properties(fault_roudi_tests PROPERTIES DEPENDS roudi_stop RUN_SERIAL TRUE LABELS "integration;fault" TIMEOUT 300)
# Two experiments on the RouDi the first one started (Stack::EnsureRoudi): needs none running.
add_test(NAME integration_shared_roudi COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/shared_roudi.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_shared_roudi PROPERTIES DEPENDS roudi_stop RUN_SERIAL TRUE LABELS integration TIMEOUT 300)
# A monitor in one network namespace, the rig in another, RTPS on the veth between (issue 9).
# Results that stay true (issue 21): the short scenarios against experiments/expected, and a moved
# figure caught (docs/results.md).
add_test(NAME unit_results_py COMMAND python3 ${CMAKE_SOURCE_DIR}/experiments/results_test.py)
set_tests_properties(unit_results_py PROPERTIES LABELS unit)
add_test(NAME unit_t1_it2_study_py COMMAND python3 ${CMAKE_SOURCE_DIR}/experiments/t1_it2_study_test.py)
set_tests_properties(unit_t1_it2_study_py PROPERTIES LABELS unit)
add_test(NAME integration_results COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/results_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_results PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 600)
add_test(NAME integration_identify COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/identify_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_identify PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 900)
add_test(NAME integration_thrust_stand COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/thrust_stand_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_thrust_stand PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 600)
# The in-process engine's data.csv byte-identical to the full stack's, for every shipped plugin.
add_test(NAME integration_inproc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/inproc_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_inproc PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 600)
# Campaigns: runs.csv and summary.json, reproducible with any number of workers, failures counted.
add_test(NAME integration_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/campaign_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_campaign PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 600)
# A recorded run through its own controller (every command back) and another.
add_test(NAME integration_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/replay_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_replay PROPERTIES LABELS integration TIMEOUT 300)
# The same campaign through a real single-node Slurm (munged, slurmctld, slurmd started by the test).
add_test(NAME integration_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/slurm_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_slurm PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME integration_netns_rtps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/netns_rtps.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_netns_rtps PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 120)
# The web ground station in headless Chromium: plots update, the operator's setpoint is followed.
add_test(NAME integration_web_e2e COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/web_e2e.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_web_e2e PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 180)
# The Foxglove WebSocket protocol with its reference client (@foxglove/ws-protocol), against the monitor.
add_test(NAME integration_foxglove COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/foxglove.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_foxglove PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 180)
# MCAP recordings (an experiment's run.mcap, a live record) read by @mcap/core, against the CSVs.
add_test(NAME integration_mcap COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/mcap.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_mcap PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 240)
# Not deniable: half-sent heads from one address, a 2 MB header line, against the real binary.
add_test(NAME integration_web_limits COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/web_limits.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_web_limits PROPERTIES LABELS "integration;security" TIMEOUT 120)

# The systemd units of a staged install, verified by systemd-analyze (issue 8). Registered even
# without the tool: the script then skips (exit 77), which CI counts as a failure.
add_test(NAME service_units COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/verify_units.sh ${CMAKE_BINARY_DIR})
set_tests_properties(service_units PROPERTIES LABELS integration TIMEOUT 120)

# The controller SDK from a staged install: headers alone, the scaffold of every language and
# plant built and checked, deliberately bad plugins refused with the right kind (issue 19).
add_test(NAME integration_sdk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk/sdk_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_sdk PROPERTIES FIXTURES_REQUIRED roudi LABELS integration TIMEOUT 900)

# The Debian package (issue 8), built by CPack and checked without installing it.
add_test(NAME package_deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/package_deb.sh ${CMAKE_BINARY_DIR})
set_tests_properties(package_deb PROPERTIES LABELS integration TIMEOUT 300)

# DDS Security: authentication, access control by role, the rogue CA (issue 10).
add_test(NAME integration_security COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/security_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(integration_security PROPERTIES FIXTURES_REQUIRED roudi LABELS "integration;security" TIMEOUT 300)

# libFuzzer targets (tests/fuzz/): the config loader and the command decoder and validator, built
# with clang in <build>/fuzz and run briefly (20 s each); `make fuzz` runs them longer.
add_test(NAME fuzz_brief COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh ${CMAKE_BINARY_DIR} 20)
set_tests_properties(fuzz_brief PROPERTIES LABELS fuzz TIMEOUT 600)

# The lab PC, proven on a booted systemd (issue 16): the package installed on a clean Debian 12
# root booted as a container, its units' lifecycle, hardening, two rigs, reboot, purge, upgrade.
# Always registered: a machine that cannot boot the container fails it, with the reason. Alone,
# because its rigs load both CPUs and its container shares the machine's network.
add_test(NAME system_lab_pc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/system/lab_pc.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(system_lab_pc PROPERTIES LABELS system RUN_SERIAL TRUE TIMEOUT 2400)

# Every test of this directory reports its skips to ctest (see rotorlab_report_skips).
get_property(rotorlab_all_tests DIRECTORY PROPERTY TESTS)
rotorlab_report_skips(${rotorlab_all_tests})
