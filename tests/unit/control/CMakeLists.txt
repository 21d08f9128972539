# Unit tests of server/autonomy/control: velocity limits, the holonomic path follower and
# the raw-lidar safety layer, with kinematic bases and synthetic scans.
include(GoogleTest)
add_executable(youbot_control_tests control_test.cc)
target_include_directories(youbot_control_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_control_tests PRIVATE youbot_autonomy_control youbot_autonomy_localization GTest::gtest_main)
gtest_discover_tests(youbot_control_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;control")
