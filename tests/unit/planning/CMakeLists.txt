# Unit tests of server/autonomy/planning on small synthetic grids.
include(GoogleTest)
add_executable(youbot_planning_tests planning_test.cc)
target_include_directories(youbot_planning_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_planning_tests PRIVATE youbot_autonomy_planning GTest::gtest_main)
gtest_discover_tests(youbot_planning_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;planning")
