# tests/browser: the dashboard in headless Debian chromium (playwright-core from
# web/node_modules, installed by `make deps`) against the real youbot-server binary.
if(NOT TARGET youbot-server)
  message(STATUS "tests/browser: no youbot-server target, browser test not registered")
  return()
endif()
find_program(YOUBOT_NODE node)
if(NOT YOUBOT_NODE)
  message(STATUS "tests/browser: node not found, browser test not registered")
  return()
endif()
if(NOT DEFINED YOUBOT_PYTHON)
  set(YOUBOT_PYTHON /usr/bin/python3)
endif()

add_test(NAME browser_dashboard
  COMMAND ${YOUBOT_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(browser_dashboard PROPERTIES
  TIMEOUT 900
  LABELS browser
  ENVIRONMENT "YOUBOT_SERVER=$<TARGET_FILE:youbot-server>;YOUBOT_WEB_NODE_MODULES=${PROJECT_SOURCE_DIR}/web/node_modules;PLAYWRIGHT_CHROMIUM=/usr/bin/chromium;YOUBOT_PYTHON=${YOUBOT_PYTHON};YOUBOT_ARTIFACTS=${CMAKE_CURRENT_SOURCE_DIR}/artifacts")
