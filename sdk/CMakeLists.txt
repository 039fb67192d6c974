# The controller SDK (docs/sdk.md): what a lab user's out-of-tree controller builds against, installed
# by `cmake --install` (component "dev", the rotorlab-dev package):
#   include/rotorlab/plugin_api.h            the C ABI
#   include/rotorlab/{plugin,law_controller,two_axis_controller}.hpp   the C++ shells
#   include/rotorlab/control/*.hpp, include/rotorlab/common/{result,json,signal_limits}.hpp
#   <libdir>/librotorlab_control.a, librotorlab_common.a                rotorlab::control
#   <libdir>/cmake/rotorlab/   find_package(rotorlab 0.4) and rotorlab_add_controller()
#   <libdir>/pkgconfig/rotorlab-plugin.pc   the C ABI for C plugins built without CMake
# Every installed header includes only SDK headers, Eigen and the C/C++ standard library
# (tests/sdk/sdk_test.sh checks it by compiling each one alone against the staged install).

set(ROTORLAB_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rotorlab)

foreach(target rotorlab_common rotorlab_control rotorlab_plugin_api rotorlab_plugin_abi)
  string(REPLACE "rotorlab_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
endforeach()
target_include_directories(rotorlab_plugin_api INTERFACE $<INSTALL_INTERFACE:include>)

install(FILES ${PROJECT_SOURCE_DIR}/plugins/api/include/rotorlab/plugin_api.h ${PROJECT_SOURCE_DIR}/plugins/api/include/rotorlab/plugin.hpp
              ${PROJECT_SOURCE_DIR}/plugins/api/include/rotorlab/law_controller.hpp ${PROJECT_SOURCE_DIR}/plugins/api/include/rotorlab/two_axis_controller.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rotorlab COMPONENT dev)
install(FILES ${PROJECT_SOURCE_DIR}/common/include/rotorlab/common/result.hpp ${PROJECT_SOURCE_DIR}/common/include/rotorlab/common/json.hpp
              ${PROJECT_SOURCE_DIR}/common/include/rotorlab/common/signal_limits.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rotorlab/common COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/control/include/rotorlab/control DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rotorlab COMPONENT dev
        FILES_MATCHING PATTERN "*.hpp")

install(TARGETS rotorlab_common rotorlab_control rotorlab_plugin_api rotorlab_plugin_abi EXPORT rotorlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rotorlabTargets NAMESPACE rotorlab:: DESTINATION ${ROTORLAB_CMAKE_DIR} COMPONENT dev)

include(CMakePackageConfigHelpers)
configure_package_config_file(rotorlabConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/rotorlabConfig.cmake INSTALL_DESTINATION ${ROTORLAB_CMAKE_DIR})
# 0.x: a minor version may change the ABI, so 0.4 accepts 0.4.* only.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rotorlabConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rotorlabConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rotorlabConfigVersion.cmake rotorlabController.cmake
        DESTINATION ${ROTORLAB_CMAKE_DIR} COMPONENT dev)

# pkg-config, relocatable: the prefix is found from the .pc file's own place.
file(RELATIVE_PATH ROTORLAB_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(rotorlab-plugin.pc.in ${CMAKE_CURRENT_BINARY_DIR}/rotorlab-plugin.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rotorlab-plugin.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
