# youbot_perception: table candidates from the map, circle fits, depth-cloud processing,
# object segmentation and table classification. Pure functions on plain data.
add_library(youbot_perception
  circle_fit.cc
  clustering.cc
  depth_cloud.cc
  object_estimator.cc
  table_classifier.cc
  table_detector.cc
  table_top.cc)
target_include_directories(youbot_perception PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(youbot_perception
  PUBLIC youbot_robot_io Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE opencv_imgproc)
