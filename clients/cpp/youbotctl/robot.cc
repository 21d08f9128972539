// Handlers of the RobotService verbs.
#include <algorithm>
#include <chrono>
#include <numbers>

#include "clients/cpp/youbotctl/calls.h"
#include "clients/cpp/youbotctl/commands.h"
#include "clients/cpp/youbotctl/format.h"

namespace youbot::ctl {
namespace {

using Stub = v1::RobotService::Stub;
using Clock = std::chrono::steady_clock;

// The server stops the base when no command came for 0.5 s; resend well within that.
constexpr auto kDriveResendPeriod = std::chrono::milliseconds(100);

v1::CommandAck SetVelocity(Session& session, double forward, double lateral, double yaw_rate) {
  v1::SetBaseVelocityRequest request;
  request.mutable_velocity()->set_forward(forward);
  request.mutable_velocity()->set_lateral(lateral);
  request.mutable_velocity()->set_yaw_rate(yaw_rate);
  return Unary(session, "SetBaseVelocity", session.robot(), &Stub::SetBaseVelocity, request);
}

int PrintAck(Session& session, const v1::CommandAck& ack) {
  session.Print(ack, FormatAck);
  return kExitOk;
}

}  // namespace

int RunState(Session& session, const Args&) {
  auto state = Unary(session, "GetState", session.robot(), &Stub::GetState, v1::GetStateRequest());
  session.Print(state, FormatState);
  return kExitOk;
}

int RunStreamState(Session& session, const Args& args) {
  v1::StreamStateRequest request;
  request.set_max_rate_hz(args.Number("rate", 5.0));
  if (request.max_rate_hz() <= 0) throw UsageError("--rate must be above 0");
  const long long count = args.Integer("count", 0, 0, 1'000'000'000);
  long long seen = 0;
  ReadStream<v1::RobotState>(
      session, "StreamState",
      [&](grpc::ClientContext* context) { return session.robot().StreamState(context, request); },
      [&](const v1::RobotState& state) {
        session.Print(state, FormatStateLine);
        return count == 0 || ++seen < count;
      });
  return kExitOk;
}

int RunDrive(Session& session, const Args& args) {
  const double forward = args.Number("forward", 0.0);
  const double lateral = args.Number("lateral", 0.0);
  const double yaw_rate = args.Number("yaw-rate", 0.0);
  const double duration = args.Number("duration", 1.0);
  if (duration <= 0 || duration > 3600) throw UsageError("--duration must be in (0, 3600] s");

  auto armed = session.interrupts().Arm();
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(duration));
  int commands = 0;
  try {
    while (true) {
      SetVelocity(session, forward, lateral, yaw_rate);
      ++commands;
      const auto now = Clock::now();
      if (now >= end) break;
      if (session.interrupts().SleepFor(std::min<Clock::duration>(kDriveResendPeriod, end - now)))
        break;
      if (Clock::now() >= end) break;
    }
  } catch (const RpcError&) {
    if (commands > 0) {
      try {
        SetVelocity(session, 0, 0, 0);
      } catch (const RpcError&) {  // the first error is the one to report
      }
    }
    throw;
  }
  auto ack = SetVelocity(session, 0, 0, 0);
  const double driven = std::chrono::duration<double>(Clock::now() - start).count();
  if (session.options().json) {
    session.PrintJson(ack);
  } else {
    session.PrintText(Fmt("drove %.2f s (%d commands), stopped at sim_time %.3f%s", driven,
                          commands, ack.sim_time(),
                          session.interrupts().interrupted() ? " (interrupted)" : ""));
  }
  return session.interrupts().interrupted() ? kExitInterrupted : kExitOk;
}

int RunStop(Session& session, const Args&) {
  return PrintAck(session, SetVelocity(session, 0, 0, 0));
}

int RunArm(Session& session, const Args& args) {
  const double scale = args.Has("degrees") ? std::numbers::pi / 180.0 : 1.0;
  v1::SetArmJointsRequest request;
  for (size_t i = 0; i < 5; ++i) {
    request.add_positions(scale * args.NumberAt(i, Fmt("j%zu", i + 1)));
  }
  return PrintAck(session,
                  Unary(session, "SetArmJoints", session.robot(), &Stub::SetArmJoints, request));
}

int RunGripper(Session& session, const Args& args) {
  const std::string& what = args.positionals().at(0);
  if (what != "open" && what != "close") {
    throw UsageError("gripper: expected open or close, got \"" + what + "\"");
  }
  v1::SetGripperRequest request;
  request.set_open(what == "open");
  return PrintAck(session,
                  Unary(session, "SetGripper", session.robot(), &Stub::SetGripper, request));
}

int RunPan(Session& session, const Args& args) {
  v1::SetCasingPanRequest request;
  request.set_pan(args.NumberAt(0, "pan angle (rad)"));
  return PrintAck(session,
                  Unary(session, "SetCasingPan", session.robot(), &Stub::SetCasingPan, request));
}

int RunEstop(Session& session, const Args& args) {
  v1::EmergencyStopRequest request;
  request.set_reason(args.positionals().empty() ? "youbotctl estop" : args.positionals()[0]);
  return PrintAck(session, Unary(session, "EmergencyStop", session.robot(),
                                 &Stub::EmergencyStop, request));
}

int RunRelease(Session& session, const Args&) {
  return PrintAck(session, Unary(session, "ReleaseEmergencyStop", session.robot(),
                                 &Stub::ReleaseEmergencyStop, v1::ReleaseEmergencyStopRequest()));
}

}  // namespace youbot::ctl
