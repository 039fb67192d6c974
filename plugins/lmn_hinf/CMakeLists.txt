# The LMN H∞ law and its synthesis as a static library (unit-tested in-process), the plugin as a
# thin shell.
add_library(rotorlab_lmn_law STATIC lmn_law.cpp)
target_include_directories(rotorlab_lmn_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotorlab_lmn_law PUBLIC rotorlab::control rotorlab::plants)
set_target_properties(rotorlab_lmn_law PROPERTIES POSITION_INDEPENDENT_CODE ON)
rotorlab_target_defaults(rotorlab_lmn_law)

rotorlab_plugin(lmn_hinf SOURCES lmn_plugin.cpp DEPS rotorlab_lmn_law)

rotorlab_unit_test(lmn_unit_tests SOURCES tests/lmn_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_guard.cpp DEPS rotorlab_lmn_law ${CMAKE_DL_LIBS})
if(TARGET lmn_unit_tests)
  target_include_directories(lmn_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
