# The plugin ABI (C header + C++ helper) and one folder per controller plugin.
rotorlab_library(plugin_api PUBLIC_DEPS rotorlab::common)
# The C ABI alone (plugin_api.h), for plugins in C: no C++ library behind it.
add_library(rotorlab_plugin_abi INTERFACE)
target_include_directories(rotorlab_plugin_abi INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/api/include> $<INSTALL_INTERFACE:include>)
add_library(rotorlab::plugin_abi ALIAS rotorlab_plugin_abi)
target_include_directories(rotorlab_plugin_api INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/api/include>)

# rotorlab_plugin(name SOURCES ... DEPS ...): a dlopen-able module librotorlab_<name>.so in
# <build>/lib/rotorlab/plugins, exporting only the entry symbol.
function(rotorlab_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rotorlab_plugin_${name} MODULE ${ARG_SOURCES})
  target_link_libraries(rotorlab_plugin_${name} PRIVATE rotorlab::plugin_api ${ARG_DEPS})
  set_target_properties(rotorlab_plugin_${name} PROPERTIES
    OUTPUT_NAME rotorlab_${name}
    LIBRARY_OUTPUT_DIRECTORY ${ROTORLAB_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(rotorlab_plugin_${name} PRIVATE -Wl,--no-undefined)
  rotorlab_target_defaults(rotorlab_plugin_${name})
  # A private directory, where rotorlabd looks for it (../lib/rotorlab/plugins from its binary),
  # whatever the platform's multiarch libdir.
  install(TARGETS rotorlab_plugin_${name} LIBRARY DESTINATION lib/rotorlab/plugins)
endfunction()

add_subdirectory(trms_pid)
add_subdirectory(pid_c)
add_subdirectory(lqg)
add_subdirectory(quad_pid)
add_subdirectory(flc)
add_subdirectory(lmn_hinf)
add_subdirectory(open_loop)
