# libFuzzer targets (issue 10), a project of their own so that clang builds only what they fuzz:
# the deployment and scenario loaders (config/, with their [[excitation]] tables and includes), and
# the command decoder and validator (protocol/src/command.cpp, the excite verb's TOML included). Built and run by tests/fuzz/run.sh.
cmake_minimum_required(VERSION 3.22)
project(rotorlab_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(tomlplusplus REQUIRED)
set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(sanitize -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
add_library(fuzzed STATIC ${root}/config/src/deployment.cpp ${root}/config/src/scenario.cpp ${root}/config/src/section.cpp
            ${root}/config/src/excitation_tables.cpp ${root}/config/src/includes.cpp ${root}/control/src/excitation.cpp
            ${root}/protocol/src/command.cpp ${root}/common/src/json.cpp)
target_include_directories(fuzzed PUBLIC ${root}/config/include ${root}/config/src ${root}/common/include ${root}/protocol/include ${root}/control/include)
target_link_libraries(fuzzed PUBLIC tomlplusplus::tomlplusplus)
target_compile_options(fuzzed PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
foreach(target fuzz_config fuzz_command)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE fuzzed)
  target_compile_options(${target} PRIVATE ${sanitize})
  target_link_options(${target} PRIVATE ${sanitize})
endforeach()
