# Tests: unit (GoogleTest per module on synthetic data), integration (server in-process
# against the sim), e2e (the real server binary driven by the Python client), browser
# (the dashboard in headless Chromium). Benchmarks live in bench/ and are not tests.
foreach(dir unit integration e2e browser fuzz load)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(TARGET youbot_sim AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
