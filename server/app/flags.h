// flags: youbot-server's command line, parsed into a ServerConfig.
#ifndef YOUBOT_SERVER_APP_FLAGS_H_
#define YOUBOT_SERVER_APP_FLAGS_H_

#include <string>
#include <vector>

#include "server/app/server_app.h"

namespace youbot::server {

struct FlagDefaults {
  std::string scenario_path;  // the default house
  std::string web_root;
  std::string proto_root;
};

struct FlagResult {
  enum class Outcome { kRun, kHelp, kError } outcome = Outcome::kRun;
  ServerConfig config;
  std::string error;  // for kError: what is wrong and what to do
};

FlagResult ParseFlags(const std::vector<std::string>& args, const FlagDefaults& defaults);
std::string Usage(const FlagDefaults& defaults);

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_APP_FLAGS_H_
