# Unit tests of server/autonomy/missions behaviours on synthetic sensor frames.
include(GoogleTest)
if(NOT TARGET youbot_autonomy_missions)
  return()
endif()
function(youbot_missions_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE youbot_autonomy_missions youbot_autonomy_localization GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;missions")
endfunction()
youbot_missions_test(youbot_transfer_behavior_tests transfer_objects_behavior_test.cc table_check_test.cc
  nudge_history_test.cc placement_reports_test.cc)
youbot_missions_test(youbot_identify_tables_behavior_tests identify_tables_behavior_test.cc)
