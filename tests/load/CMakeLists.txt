# tests/load: a bounded load test. youbot-load (C++) puts 200 GetState callers, 20
# StreamMap subscribers and 50 dashboard viewers on the real youbot-server over loopback
# while test_load.py runs an exploration through the Python client; `make bench` (suite
# "api") uses the same load generator in-process.
add_library(youbot_load_gen STATIC load_gen.cc)
target_include_directories(youbot_load_gen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_load_gen PUBLIC youbot_proto gRPC::grpc++ Boost::boost Threads::Threads)

add_executable(youbot-load load_main.cc)
target_link_libraries(youbot-load PRIVATE youbot_load_gen)

if(NOT TARGET youbot-server)
  return()
endif()
if(NOT DEFINED YOUBOT_PYTHON)
  set(YOUBOT_PYTHON /usr/bin/python3)
endif()
add_test(NAME load_explore_under_load
  COMMAND ${YOUBOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_load.py
          --server $<TARGET_FILE:youbot-server> --load $<TARGET_FILE:youbot-load>
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(load_explore_under_load PROPERTIES
  TIMEOUT 900
  LABELS "load"
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
