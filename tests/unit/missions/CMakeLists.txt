# Unit tests of server/autonomy/missions behaviours on synthetic sensor frames.
include(GoogleTest)
if(NOT TARGET youbot_autonomy_missions)
  return()
endif()
add_executable(youbot_transfer_behavior_tests transfer_objects_behavior_test.cc table_check_test.cc)
target_include_directories(youbot_transfer_behavior_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_transfer_behavior_tests PRIVATE youbot_autonomy_missions youbot_autonomy_localization
                      GTest::gtest_main)
gtest_discover_tests(youbot_transfer_behavior_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;missions")
