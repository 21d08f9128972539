// The command table of youbotctl: every verb, its arguments, its flags and its handler.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_COMMANDS_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_COMMANDS_H_

#include <span>
#include <string_view>
#include <vector>

#include "clients/cpp/youbotctl/args.h"
#include "clients/cpp/youbotctl/session.h"

namespace youbot::ctl {

using Handler = int (*)(Session&, const Args&);

struct Command {
  std::string_view name;      // one word ("state") or two ("mission get")
  std::string_view synopsis;  // positional arguments, for the usage
  std::string_view summary;
  size_t min_args = 0;
  size_t max_args = 0;
  std::vector<FlagSpec> flags;
  Handler run = nullptr;
};

std::span<const Command> Commands();
// The flags every command accepts.
std::span<const FlagSpec> GlobalFlags();

// Handlers, one per verb, grouped by service (robot.cc, simulation.cc, missions.cc, maps.cc).
int RunState(Session&, const Args&);
int RunStreamState(Session&, const Args&);
int RunDrive(Session&, const Args&);
int RunStop(Session&, const Args&);
int RunArm(Session&, const Args&);
int RunGripper(Session&, const Args&);
int RunPan(Session&, const Args&);
int RunEstop(Session&, const Args&);
int RunRelease(Session&, const Args&);

int RunReset(Session&, const Args&);
int RunSpeed(Session&, const Args&);
int RunPause(Session&, const Args&);
int RunResume(Session&, const Args&);
int RunStatus(Session&, const Args&);
int RunTruth(Session&, const Args&);
int RunHealth(Session&, const Args&);

int RunExplore(Session&, const Args&);
int RunIdentify(Session&, const Args&);
int RunTransfer(Session&, const Args&);
int RunScriptedDrive(Session&, const Args&);
int RunMissions(Session&, const Args&);
int RunMissionGet(Session&, const Args&);
int RunMissionWatch(Session&, const Args&);
int RunMissionWait(Session&, const Args&);
int RunMissionCancel(Session&, const Args&);

int RunMapGet(Session&, const Args&);
int RunMapStream(Session&, const Args&);
int RunMapExport(Session&, const Args&);
int RunTables(Session&, const Args&);

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_COMMANDS_H_
