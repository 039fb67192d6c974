# libFuzzer targets (issue 10), a project of their own so that clang builds only what they fuzz:
# the deployment and scenario loaders (config/, with their [[excitation]] tables and includes), the
# command decoder and validator (protocol/src/command.cpp, the excite verb's TOML included), and the
# web station's request path (tools/web: Beast's parse of a head, its route, Foxglove client
# messages; issue 24). Built and run by tests/fuzz/run.sh.
cmake_minimum_required(VERSION 3.22)
project(rotorlab_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(tomlplusplus REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(sanitize -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
add_library(fuzzed STATIC ${root}/config/src/deployment.cpp ${root}/config/src/scenario.cpp ${root}/config/src/section.cpp
            ${root}/config/src/excitation_tables.cpp ${root}/config/src/includes.cpp ${root}/control/src/excitation.cpp
            ${root}/protocol/src/command.cpp ${root}/common/src/json.cpp ${root}/common/src/number_text.cpp)
target_include_directories(fuzzed PUBLIC ${root}/config/include ${root}/config/src ${root}/common/include ${root}/protocol/include ${root}/control/include)
target_link_libraries(fuzzed PUBLIC tomlplusplus::tomlplusplus)
target_compile_options(fuzzed PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
foreach(target fuzz_config fuzz_command)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE fuzzed)
  target_compile_options(${target} PRIVATE ${sanitize})
  target_link_options(${target} PRIVATE ${sanitize})
endforeach()
add_library(fuzzed_web STATIC ${root}/tools/web/src/routing.cpp ${root}/tools/web/src/foxglove.cpp)
target_include_directories(fuzzed_web PUBLIC ${root}/tools/web/include ${root}/tools/web/src)
target_compile_definitions(fuzzed_web PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
target_link_libraries(fuzzed_web PUBLIC Boost::headers nlohmann_json::nlohmann_json)
target_compile_options(fuzzed_web PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)
add_executable(fuzz_web fuzz_web.cpp)
target_link_libraries(fuzz_web PRIVATE fuzzed_web)
target_compile_options(fuzz_web PRIVATE ${sanitize})
target_link_options(fuzz_web PRIVATE ${sanitize})
