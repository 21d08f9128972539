# The localization modes without continuous GPS, through the Autonomy facade.
add_executable(slam_localization_test slam_localization_test.cc)
target_link_libraries(slam_localization_test PRIVATE youbot_autonomy youbot_autonomy_localization GTest::gtest_main)
gtest_discover_tests(slam_localization_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;slam" TIMEOUT 600)
