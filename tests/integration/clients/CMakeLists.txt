# Client tests: youbotctl (clients/cpp) and the Node example (clients/node) driving the
# real youbot-server binary. Each ctest entry is one test class of client_tests.py
# (standard-library Python); a class with a server starts its own at speed 0 on
# ephemeral ports. tests/ is configured after server/ and clients/, so the targets exist.
if(NOT TARGET youbotctl)
  message(STATUS "tests/integration/clients: youbotctl not built; client tests not registered")
  return()
endif()
if(NOT DEFINED YOUBOT_PYTHON)
  set(YOUBOT_PYTHON /usr/bin/python3)
endif()

set(_args ${YOUBOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/client_tests.py
  --youbotctl $<TARGET_FILE:youbotctl>)
set(_classes YoubotctlUsageTest)
if(TARGET youbot-server)
  list(APPEND _args --server $<TARGET_FILE:youbot-server>)
  list(APPEND _classes YoubotctlTest YoubotctlTokenTest YoubotctlTlsTest)
  find_program(YOUBOT_NODE node)
  if(YOUBOT_NODE)
    list(APPEND _args --node ${YOUBOT_NODE} --node-dir ${PROJECT_SOURCE_DIR}/clients/node)
    list(APPEND _classes NodeExampleTest)
  else()
    message(STATUS "tests/integration/clients: node not found; Node example test not registered")
  endif()
else()
  message(STATUS "tests/integration/clients: no youbot-server target; server tests not registered")
endif()

foreach(_class IN LISTS _classes)
  add_test(NAME clients_${_class} COMMAND ${_args} ${_class})
  set_tests_properties(clients_${_class} PROPERTIES
    TIMEOUT 600
    LABELS "integration;clients"
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endforeach()
