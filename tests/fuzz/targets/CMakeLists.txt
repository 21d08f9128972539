# The libFuzzer targets, as their own small project: tests/fuzz/CMakeLists.txt builds it
# with clang++ through ExternalProject. YOUBOT_SOURCE_DIR is the repository root.
cmake_minimum_required(VERSION 3.22)
project(youbot_fuzzers LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT YOUBOT_SOURCE_DIR)
  message(FATAL_ERROR "set YOUBOT_SOURCE_DIR to the repository root")
endif()

find_package(nlohmann_json 3.11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

set(YOUBOT_FUZZ_FLAGS
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g)

function(youbot_fuzzer name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${YOUBOT_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${YOUBOT_FUZZ_FLAGS})
  target_include_directories(${name} PRIVATE ${YOUBOT_SOURCE_DIR})
endfunction()

# (a) The scenario loader.
if(EXISTS ${YOUBOT_SOURCE_DIR}/sim/scenario/scenario.cc)
  youbot_fuzzer(scenario_fuzzer
    scenario_fuzzer.cc
    ${YOUBOT_SOURCE_DIR}/sim/scenario/scenario.cc)
  target_link_libraries(scenario_fuzzer PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
endif()

# (b) WebSocket client frames, as the dashboard gateway reads them.
if(EXISTS ${YOUBOT_SOURCE_DIR}/server/dashboard/static_files.cc)
  find_package(Boost 1.74 REQUIRED)
  find_package(Threads REQUIRED)
  youbot_fuzzer(ws_frame_fuzzer
    ws_frame_fuzzer.cc
    ${YOUBOT_SOURCE_DIR}/server/dashboard/static_files.cc)
  target_link_libraries(ws_frame_fuzzer PRIVATE Boost::boost nlohmann_json::nlohmann_json
                        Threads::Threads)
endif()
