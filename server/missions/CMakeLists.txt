# youbot_server_missions: the mission runner and the mission kinds it runs.
add_library(youbot_server_missions STATIC
  mission_runner.cc
  scripted_drive.cc
  explore_mission.cc
  identify_tables_mission.cc
  transfer_objects_mission.cc)
target_include_directories(youbot_server_missions PUBLIC ${PROJECT_SOURCE_DIR})
# youbot_autonomy is defined in server/autonomy (added before this folder).
target_link_libraries(youbot_server_missions PUBLIC youbot_autonomy youbot_proto youbot_robot_io)
