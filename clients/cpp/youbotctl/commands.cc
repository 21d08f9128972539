#include "clients/cpp/youbotctl/commands.h"

namespace youbot::ctl {

std::span<const FlagSpec> GlobalFlags() {
  static const std::vector<FlagSpec> kFlags = {
      {"target", "HOST:PORT", "server address (default 127.0.0.1:50051, or $YOUBOT_TARGET)"},
      {"token", "TOKEN", "bearer token for calls that move the robot (or $YOUBOT_TOKEN)"},
      {"tls", "", "connect with TLS, trusting the system's CA roots"},
      {"tls-ca", "PEM", "connect with TLS, trusting this CA/certificate file (or $YOUBOT_TLS_CA)"},
      {"json", "", "print responses as JSON, one message per line"},
      {"deadline", "S", "deadline of each unary call in seconds (default 30)"},
      {"help", "", "print the usage"},
  };
  return kFlags;
}

std::span<const Command> Commands() {
  static const FlagSpec kWait{"wait", "", "watch the mission with a progress line until it ends"};
  static const FlagSpec kRequestId{"request-id", "ID", "idempotency key of the start"};
  static const std::vector<Command> kCommands = {
      {"state", "", "print the robot's latest state", 0, 0, {}, RunState},
      {"stream-state", "", "print states as they come, until Ctrl-C", 0, 0,
       {{"rate", "HZ", "at most this many states per second (default 5)"},
        {"count", "N", "stop after N states"}},
       RunStreamState},
      {"drive", "", "drive the base for a while, then stop", 0, 0,
       {{"forward", "M/S", "forward speed (default 0)"},
        {"lateral", "M/S", "speed to the left (default 0)"},
        {"yaw-rate", "RAD/S", "turn rate, counter-clockwise (default 0)"},
        {"duration", "S", "wall-clock seconds to drive (default 1)"}},
       RunDrive},
      {"stop", "", "stop the base (zero velocity)", 0, 0, {}, RunStop},
      {"arm", "J1 J2 J3 J4 J5", "set the arm joint targets (rad)", 5, 5,
       {{"degrees", "", "the joint values are in degrees"}}, RunArm},
      {"gripper", "open|close", "open or close the gripper", 1, 1, {}, RunGripper},
      {"pan", "RAD", "point the depth sensor casing", 1, 1, {}, RunPan},
      {"estop", "[REASON]", "emergency stop: stop the base, cancel the mission, latch", 0, 1,
       {}, RunEstop},
      {"release", "", "release a latched emergency stop", 0, 0, {}, RunRelease},
      {"reset", "", "rebuild the world", 0, 0,
       {{"seed", "N", "a house from the seeded generator"},
        {"scenario", "FILE", "a scenario JSON file on this machine (sent inline)"},
        {"scenario-path", "PATH", "a scenario JSON file on the server's disk"},
        {"default", "", "the server's default house"},
        {"mode", "MODE", "gps_always, gps_periodic or none (default: the scenario's)"},
        {"lidar-noise", "M", "lidar range noise stddev"},
        {"wheel-slip", "R", "relative wheel slip stddev"},
        {"depth-noise", "M", "depth noise stddev"},
        {"noise-seed", "N", "seed of every noise source"},
        {"cancel-mission", "", "cancel a running mission first instead of failing"}},
       RunReset},
      {"speed", "X", "set the real-time factor (0 = as fast as possible)", 1, 1, {}, RunSpeed},
      {"pause", "", "freeze sim time", 0, 0, {}, RunPause},
      {"resume", "", "let sim time run again", 0, 0, {}, RunResume},
      {"status", "", "print the simulation's status", 0, 0, {}, RunStatus},
      {"truth", "", "print simulator ground truth (evaluation only)", 0, 0, {}, RunTruth},
      {"health", "[SERVICE]", "ask grpc.health.v1 whether the server is serving", 0, 1,
       {{"wait", "S", "retry until SERVING, up to S seconds"}}, RunHealth},
      {"explore", "", "start an exploration", 0, 0,
       {kWait, kRequestId, {"max-duration", "S", "sim-time limit, 0 = none"}}, RunExplore},
      {"identify", "", "start table identification", 0, 0,
       {kWait, kRequestId, {"explore-first", "", "explore first when there is no map"}},
       RunIdentify},
      {"transfer", "", "start moving objects between tables", 0, 0,
       {kWait, kRequestId,
        {"source", "KIND|ID", "source table: easy (default), hard, or a table id"},
        {"target-table", "KIND|ID", "target table: empty (default), or a table id"},
        {"full-chain", "", "explore and identify first when needed"}},
       RunTransfer},
      {"demo-drive", "", "start the scripted demo drive (forward, sideways, turn, stop)", 0, 0, {kWait, kRequestId, {"speed-scale", "X", "scale every segment's speed, (0, 1]"}},
       RunScriptedDrive},
      {"missions", "", "list missions, newest first", 0, 0,
       {{"limit", "N", "at most N missions"}}, RunMissions},
      {"mission get", "ID", "print one mission", 1, 1, {}, RunMissionGet},
      {"mission watch", "ID", "watch a mission with a progress line until it ends", 1, 1, {},
       RunMissionWatch},
      {"mission wait", "ID", "block until the mission ends", 1, 1,
       {{"timeout", "S", "give up after S seconds of wall time (default: the server's)"}},
       RunMissionWait},
      {"mission cancel", "[ID]", "cancel a mission (default: the running one)", 0, 1, {},
       RunMissionCancel},
      {"map get", "", "print a summary of the latest map", 0, 0, {}, RunMapGet},
      {"map stream", "", "print map summaries as they change, until Ctrl-C", 0, 0,
       {{"rate", "HZ", "at most this many snapshots per second (default 2)"},
        {"count", "N", "stop after N snapshots"}},
       RunMapStream},
      {"map export", "", "save the map as PGM+YAML or PNG", 0, 0,
       {{"format", "pgm|png", "file format (default pgm)"},
        {"out", "DIR", "folder to write into (default .)"},
        {"name", "NAME", "base file name (default map)"}},
       RunMapExport},
      {"tables", "", "list the tables of the last identification", 0, 0, {}, RunTables},
  };
  return kCommands;
}

}  // namespace youbot::ctl
