# Unit tests of server/autonomy/exploration on synthetic grids.
include(GoogleTest)
add_executable(youbot_exploration_tests exploration_test.cc)
target_include_directories(youbot_exploration_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_exploration_tests PRIVATE youbot_autonomy_exploration GTest::gtest_main)
gtest_discover_tests(youbot_exploration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;exploration")
