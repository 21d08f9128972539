# tests/e2e: the real youbot-server binary driven by the Python client and its CLI, as a
# remote user would drive it (plain unittest on Debian's /usr/bin/python3, no pytest).
# Each test_*.py module is its own ctest entry and starts its own server on ephemeral ports.
if(NOT TARGET youbot-server)
  message(STATUS "tests/e2e: no youbot-server target, e2e tests not registered")
  return()
endif()
if(NOT DEFINED YOUBOT_PYTHON)
  set(YOUBOT_PYTHON /usr/bin/python3)
endif()

file(GLOB _modules RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
list(SORT _modules)
foreach(_file IN LISTS _modules)
  string(REGEX REPLACE "\\.py$" "" module ${_file})
  add_test(NAME e2e_${module}
    COMMAND ${YOUBOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_e2e.py
            --server $<TARGET_FILE:youbot-server> ${module}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(e2e_${module} PROPERTIES
    TIMEOUT 900
    LABELS e2e
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endforeach()

# test_transfer: the whole chain on the default house takes long at --speed 0; while the
# server has no transfer behaviour built in, its transfer scoring is skipped with the
# reason, and ctest reports the entry as skipped (not passed).
# test_identify_tables: 14 houses, explore then identify each (about 2.5 minutes idle).
if(TEST e2e_test_identify_tables)
  set_tests_properties(e2e_test_identify_tables PROPERTIES TIMEOUT 1800)
endif()

if(TEST e2e_test_transfer)
  set_tests_properties(e2e_test_transfer PROPERTIES
    TIMEOUT 3600
    SKIP_REGULAR_EXPRESSION "[0-9]+ passed, 0 failed, [0-9]+ skipped")
endif()

# test_transfer_hard: the hard table without GPS on one generated house (about 1000 s of sim time).
if(TEST e2e_test_transfer_hard)
  set_tests_properties(e2e_test_transfer_hard PROPERTIES TIMEOUT 3600)
endif()
