include(GoogleTest)
if(NOT TARGET youbot_perception)
  return()
endif()
add_executable(youbot_perception_tests
  circle_fit_test.cc
  classification_test.cc
  duplicate_objects_test.cc
  table_analysis_test.cc
  table_detector_test.cc)
target_link_libraries(youbot_perception_tests PRIVATE youbot_perception opencv_imgproc GTest::gtest_main)
gtest_discover_tests(youbot_perception_tests DISCOVERY_TIMEOUT 60)
