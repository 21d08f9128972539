// Text forms of the API's messages, as youbotctl prints them without --json.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_FORMAT_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_FORMAT_H_

#include <string>

#include "youbot/v1/map.pb.h"
#include "youbot/v1/mission.pb.h"
#include "youbot/v1/robot.pb.h"
#include "youbot/v1/simulation.pb.h"

namespace youbot::ctl {

// printf into a std::string.
[[gnu::format(printf, 1, 2)]] std::string Fmt(const char* format, ...);

std::string FormatPose(const v1::Pose2D& pose);    // "x=1.000 y=2.000 yaw=0.100"
std::string FormatTwist(const v1::Twist2D& twist);  // "fwd=0.300 lat=0.000 yaw=0.000"
std::string FormatAck(const v1::CommandAck& ack);
std::string FormatState(const v1::RobotState& state);      // several lines
std::string FormatStateLine(const v1::RobotState& state);  // one line, for streams
std::string FormatStatus(const v1::SimulationStatus& status);
std::string FormatTruth(const v1::GroundTruth& truth);
std::string FormatMission(const v1::Mission& mission);      // several lines
std::string FormatMissionLine(const v1::Mission& mission);  // one line
// "[########............]  40.0% RUNNING frontier coverage 31.2 m2 ...", no newline.
std::string FormatProgress(const v1::Mission& mission);
std::string FormatMap(const v1::MapSnapshot& map);
std::string FormatTables(const v1::ListTablesResponse& tables);

bool IsTerminal(v1::MissionState state);

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_FORMAT_H_
