# The localization modes without continuous GPS, through the Autonomy facade.
add_executable(slam_localization_test slam_localization_test.cc)
target_link_libraries(slam_localization_test PRIVATE youbot_autonomy youbot_autonomy_localization GTest::gtest_main)
gtest_discover_tests(slam_localization_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;slam" TIMEOUT 600)

# Odometry against the MuJoCo sim (ground truth is allowed in tests).
if(TARGET youbot_sim)
  add_executable(odometry_calibration_test odometry_calibration_test.cc)
  target_link_libraries(odometry_calibration_test PRIVATE youbot_sim youbot_autonomy_localization GTest::gtest_main)
  gtest_discover_tests(odometry_calibration_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;sim" TIMEOUT 300)
endif()
