# rotorlab_add_controller(NAME SOURCES file... [LINK target...])
#
# Builds the controller plugin librotorlab_NAME.so, the file rotorlabd loads for a deployment's
# `plugin = "NAME"` from its plugin directory: a MODULE library (dlopen-ed, never linked against),
# C++20, position-independent, every symbol hidden but the entry point that
# ROTORLAB_EXPORT_CONTROLLER (or a C plugin's own `rotorlab_plugin_entry`) exports, and linked with
# --no-undefined so that a missing symbol fails the build instead of the load. LINK adds libraries,
# e.g. rotorlab::control.
function(rotorlab_add_controller name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "rotorlab_add_controller(${name}): no SOURCES")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  # C sources only: the ABI header alone (rotorlab::plugin_abi); C++: the C++ shells too.
  set(api rotorlab::plugin_abi)
  foreach(source ${ARG_SOURCES})
    if(source MATCHES "\\.(cpp|cc|cxx|C)$")
      set(api rotorlab::plugin_api)
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE ${api} ${ARG_LINK})
  set_target_properties(${name} PROPERTIES
    PREFIX "lib" OUTPUT_NAME "rotorlab_${name}" SUFFIX ".so"
    CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${name} PRIVATE -Wl,--no-undefined)
endfunction()
