# libFuzzer targets, built with clang apart from the main (g++) build, and a short smoke
# run of each over its committed seed corpus (corpus/<target>/) as a ctest test.
#
# The fuzzers are a separate CMake project (targets/) built through ExternalProject with
# clang++ and -fsanitize=fuzzer,address,undefined; it compiles the few sources it needs
# straight from the tree. Without clang or its libFuzzer runtime, everything here is
# skipped with a message.

find_program(YOUBOT_FUZZ_CXX NAMES clang++-14 clang++)
if(NOT YOUBOT_FUZZ_CXX)
  message(STATUS "tests/fuzz: clang++ not found; fuzz targets and their smoke runs are skipped")
  return()
endif()

# Can this clang link a libFuzzer + ASan + UBSan binary (libclang-rt-14-dev)?
set(_probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
file(MAKE_DIRECTORY ${_probe_dir})
file(WRITE ${_probe_dir}/probe.cc
  "#include <cstddef>\n#include <cstdint>\n"
  "extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
execute_process(
  COMMAND ${YOUBOT_FUZZ_CXX} -fsanitize=fuzzer,address,undefined probe.cc -o probe
  WORKING_DIRECTORY ${_probe_dir}
  RESULT_VARIABLE _probe_rc
  OUTPUT_QUIET ERROR_VARIABLE _probe_err
  TIMEOUT 60)
if(NOT _probe_rc EQUAL 0)
  message(STATUS "tests/fuzz: ${YOUBOT_FUZZ_CXX} cannot link a libFuzzer binary "
                 "(Debian package libclang-rt-14-dev?); fuzz targets skipped")
  return()
endif()
message(STATUS "tests/fuzz: fuzz targets built with ${YOUBOT_FUZZ_CXX}")

set(_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/targets)
include(ExternalProject)
ExternalProject_Add(youbot_fuzzers
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/targets
  BINARY_DIR ${_fuzz_bin}
  CMAKE_ARGS
    -DCMAKE_CXX_COMPILER=${YOUBOT_FUZZ_CXX}
    -DCMAKE_BUILD_TYPE=RelWithDebInfo
    -DYOUBOT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DProtobuf_PROTOC_EXECUTABLE=${Protobuf_PROTOC_EXECUTABLE}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${_fuzz_bin}/scenario_fuzzer ${_fuzz_bin}/ws_frame_fuzzer)

# name, max input length in bytes; a target whose code has not landed is left out.
set(_fuzz_targets)
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/scenario/scenario.cc)
  list(APPEND _fuzz_targets "scenario\;8192")
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/server/dashboard/static_files.cc)
  list(APPEND _fuzz_targets "ws_frame\;4096")
endif()
foreach(_entry IN LISTS _fuzz_targets)
  list(GET _entry 0 _name)
  list(GET _entry 1 _max_len)
  add_test(NAME fuzz_${_name}_smoke
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=${_fuzz_bin}/${_name}_fuzzer
      -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_name}
      -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/dict/${_name}.dict
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/runs/${_name}
      -DRUNS=20000 -DMAX_TIME=20 -DMAX_LEN=${_max_len}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  set_tests_properties(fuzz_${_name}_smoke PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()
