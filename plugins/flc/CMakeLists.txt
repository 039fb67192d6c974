# The fuzzy law as a static library (unit-tested in-process); one plugin source built as two
# plugins, type 1 and interval type 2.
add_library(rotorlab_flc_law STATIC flc_law.cpp)
target_include_directories(rotorlab_flc_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_flc_law PUBLIC rotorlab::control rotorlab::plants)
set_target_properties(rotorlab_flc_law PROPERTIES POSITION_INDEPENDENT_CODE ON)
rotorlab_target_defaults(rotorlab_flc_law)

rotorlab_plugin(flc_t1 SOURCES flc_plugin.cpp DEPS rotorlab_flc_law)
target_compile_definitions(rotorlab_plugin_flc_t1 PRIVATE ROTORLAB_FLC_TYPE2=0)
rotorlab_plugin(flc_it2 SOURCES flc_plugin.cpp DEPS rotorlab_flc_law)
target_compile_definitions(rotorlab_plugin_flc_it2 PRIVATE ROTORLAB_FLC_TYPE2=1)

rotorlab_unit_test(flc_unit_tests SOURCES tests/flc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_guard.cpp DEPS rotorlab_flc_law ${CMAKE_DL_LIBS})
if(TARGET flc_unit_tests)
  target_include_directories(flc_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
