// commands: the dashboard's JSON commands ({"token", "command", "id", ...}), checked with
// the same token rule as gRPC (everything but "estop" needs it) and run on the SimRunner.
// Execute blocks until the sim answered; call it off the io thread.
#ifndef YOUBOT_SERVER_DASHBOARD_COMMANDS_H_
#define YOUBOT_SERVER_DASHBOARD_COMMANDS_H_

#include <string>

#include "server/runtime/sim_runner.h"
#include "server/runtime/token_auth.h"
#include "youbot/v1/dashboard.pb.h"

namespace youbot::server::dashboard {

class CommandHandler {
 public:
  CommandHandler(SimRunner& runner, MissionRunner& missions, TokenAuth auth,
                 std::string default_scenario_path)
      : runner_(runner), missions_(missions), auth_(std::move(auth)),
        default_scenario_path_(std::move(default_scenario_path)) {}

  // Parses and runs one text frame; the reply says what happened.
  v1::CommandReply Execute(const std::string& text);

 private:
  SimRunner& runner_;
  MissionRunner& missions_;
  const TokenAuth auth_;
  const std::string default_scenario_path_;
};

// "INVALID_ARGUMENT" etc.
std::string CodeName(grpc::StatusCode code);

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_COMMANDS_H_
