# The LQG law and its synthesis as a static library (unit-tested in-process, and used by
# `rotorlab design`), the plugin as a thin shell.
add_library(rotorlab_lqg_law STATIC lqg_law.cpp)
target_include_directories(rotorlab_lqg_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_lqg_law PUBLIC rotorlab::control rotorlab::plants)
set_target_properties(rotorlab_lqg_law PROPERTIES POSITION_INDEPENDENT_CODE ON)
rotorlab_target_defaults(rotorlab_lqg_law)

rotorlab_plugin(lqg SOURCES lqg_plugin.cpp DEPS rotorlab_lqg_law)

rotorlab_unit_test(lqg_unit_tests SOURCES tests/lqg_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_guard.cpp DEPS rotorlab_lqg_law ${CMAKE_DL_LIBS})
if(TARGET lqg_unit_tests)
  target_include_directories(lqg_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
