# The control laws of the shipped controllers (docs/architecture.md): pure C++ over control/ and
# plants/, below the plugins (plugins/<name>/ is each one's thin ABI shell) and the benchmarks.
# rotorlab_law(NAME SOURCES … TESTS … [MALLOC_GUARD]): a controller law as a static library
# rotorlab_NAME_law (position-independent: it is linked into the plugin module, into its unit tests
# and into the benchmarks), and its unit tests NAME_unit_tests; MALLOC_GUARD gives them
# tests/support's allocation/lock guard.
function(rotorlab_law name)
  cmake_parse_arguments(ARG "MALLOC_GUARD" "" "SOURCES;TESTS" ${ARGN})
  add_library(rotorlab_${name}_law STATIC ${ARG_SOURCES})
  target_include_directories(rotorlab_${name}_law PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(rotorlab_${name}_law PUBLIC rotorlab::control rotorlab::plants)
  set_target_properties(rotorlab_${name}_law PROPERTIES POSITION_INDEPENDENT_CODE ON)
  rotorlab_target_defaults(rotorlab_${name}_law)
  if(ARG_MALLOC_GUARD)
    rotorlab_unit_test(${name}_unit_tests SOURCES ${ARG_TESTS} ${PROJECT_SOURCE_DIR}/tests/support/malloc_guard.cpp DEPS rotorlab_${name}_law ${CMAKE_DL_LIBS})
    if(TARGET ${name}_unit_tests)
      target_include_directories(${name}_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
    endif()
  else()
    rotorlab_unit_test(${name}_unit_tests SOURCES ${ARG_TESTS} DEPS rotorlab_${name}_law)
  endif()
endfunction()

add_subdirectory(trms_pid)
add_subdirectory(lqg)
add_subdirectory(quad_pid)
add_subdirectory(flc)
add_subdirectory(lmn)
add_subdirectory(open_loop)
