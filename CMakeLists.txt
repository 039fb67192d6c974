cmake_minimum_required(VERSION 3.22)
project(rotorlab VERSION 0.4.0 LANGUAGES C CXX Fortran)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# Off in a plain build (a newer compiler's new warning must not break a user's build); `make` turns it
# on, so make demo, make test and CI treat warnings as errors.
option(ROTORLAB_WERROR "Treat warnings as errors" OFF)
option(ROTORLAB_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROTORLAB_TSAN "Build with ThreadSanitizer" OFF)
option(ROTORLAB_BUILD_TESTS "Build the test suite" ON)
option(ROTORLAB_BUILD_BENCH "Build the benchmarks" ON)

# Programs into <build>/bin, plugins into <build>/lib/rotorlab/plugins (see plugins/).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(ROTORLAB_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/rotorlab/plugins)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RotorlabTargets)
include(GNUInstallDirs)
# What install() rules name no component for is the runtime package; the SDK is "dev" (sdk/).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(iceoryx_hoofs CONFIG REQUIRED)
find_package(iceoryx_posh CONFIG REQUIRED)
find_package(CycloneDDS CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
# Boost.Beast and Asio (headers only) under `rotorlab web`'s HTTP/WebSocket server.
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

if(ROTORLAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(common)
add_subdirectory(rt)
add_subdirectory(control)
add_subdirectory(plants)
add_subdirectory(laws)
add_subdirectory(plugins)
add_subdirectory(sdk)
add_subdirectory(ipc)
add_subdirectory(config)
add_subdirectory(protocol)
add_subdirectory(plugin_host)
add_subdirectory(daemon)
add_subdirectory(drivers)
add_subdirectory(stack)
add_subdirectory(engine)
add_subdirectory(preflight)
add_subdirectory(mcap)
add_subdirectory(ident)
add_subdirectory(tools)
add_subdirectory(systemd)
if(ROTORLAB_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ROTORLAB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} PATTERN "results" EXCLUDE)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The package's changelog (Debian format, compressed as Debian's policy asks: gzip -9n).
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/packaging/changelog.gz
                   COMMAND gzip -9nc ${CMAKE_SOURCE_DIR}/packaging/changelog > ${CMAKE_BINARY_DIR}/packaging/changelog.gz
                   DEPENDS ${CMAKE_SOURCE_DIR}/packaging/changelog)
add_custom_target(rotorlab_changelog ALL DEPENDS ${CMAKE_BINARY_DIR}/packaging/changelog.gz)
install(FILES ${CMAKE_BINARY_DIR}/packaging/changelog.gz DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package (docs/service.md): `cpack -G DEB` in the build directory. Installed under /usr,
# the example deployments under /etc/rotorlab; the maintainer scripts add the rotorlab user and
# enable and start RouDi and the simulated demo rig.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rotorlab)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "rotorlab developers <rotorlab@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Real-time control daemon for rotorcraft lab rigs (TRMS, CE-150, quadrotor)")
# The extended description (lintian wants one); CPack puts the summary above it as the synopsis.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "rotorlabd is a deterministic periodic executive for control-engineering labs.
It loads controller plugins at runtime and hot-swaps them on the running rig,
exchanges sensor samples and actuator commands with a simulator or a Comedi
DAQ driver through iceoryx shared memory, and publishes state, status and
events over Cyclone DDS to monitors and a web ground station.
.
The package runs each rig as systemd services (RouDi, the driver, the
executive) with real-time scheduling granted through capabilities.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)  # install with CMAKE_INSTALL_PREFIX=/usr into a DESTDIR: the units get /usr paths
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Beyond the shared libraries dpkg-shlibdeps finds: RouDi, systemd, gnuplot for the plots.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "iceoryx, systemd, gnuplot-nox")
# The example deployments are conffiles: an upgrade keeps a lab's edits.
file(GLOB ROTORLAB_CONFFILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/config ${CMAKE_CURRENT_SOURCE_DIR}/config/*.toml)
list(TRANSFORM ROTORLAB_CONFFILES PREPEND /etc/rotorlab/)
list(JOIN ROTORLAB_CONFFILES "\n" ROTORLAB_CONFFILES_TEXT)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles "${ROTORLAB_CONFFILES_TEXT}\n")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA "${CMAKE_CURRENT_SOURCE_DIR}/packaging/postinst;${CMAKE_CURRENT_SOURCE_DIR}/packaging/prerm;${CMAKE_CURRENT_SOURCE_DIR}/packaging/postrm;${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# Two packages: rotorlab (component "runtime": everything but the SDK) and rotorlab-dev (the
# controller SDK, sdk/: headers, the static control library, the CMake package, the .pc file).
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME rotorlab)
# (CPack puts CPACK_PACKAGE_DESCRIPTION_SUMMARY above each component's description as its synopsis.)
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "${CPACK_DEBIAN_PACKAGE_DEPENDS}")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME rotorlab-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION devel)
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
# What a controller built with the SDK compiles and links against (the control library is static).
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "rotorlab (= ${PROJECT_VERSION}), libeigen3-dev, libslicot-dev, liblapack-dev, libblas-dev, libgfortran-12-dev")
set(CPACK_DEBIAN_DEV_DESCRIPTION "Controller SDK for rotorlab: write your own controller plugins
The headers of rotorlab's controller plugin ABI (C) and its C++ helpers, the
static control library the shipped controllers use (c2d, CARE/DARE, LQR,
Kalman, PID, fuzzy, H-infinity), a CMake package with
rotorlab_add_controller() and a pkg-config file for plugins written in C.
`rotorlab controller new` scaffolds a project that builds against it.")
include(CPack)
