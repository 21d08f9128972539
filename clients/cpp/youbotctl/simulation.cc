// Handlers of the SimulationService verbs, and the health check.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <fstream>
#include <sstream>

#include "clients/cpp/youbotctl/calls.h"
#include "clients/cpp/youbotctl/commands.h"
#include "clients/cpp/youbotctl/format.h"

namespace youbot::ctl {
namespace {

using Stub = v1::SimulationService::Stub;

v1::LocalizationMode ParseMode(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (text == "gps_always") return v1::GPS_ALWAYS;
  if (text == "gps_periodic") return v1::GPS_PERIODIC;
  if (text == "none") return v1::NONE;
  throw UsageError("--mode: expected gps_always, gps_periodic or none, got \"" + text + "\"");
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read scenario file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int PrintStatus(Session& session, const v1::SimulationStatus& status) {
  session.Print(status, FormatStatus);
  return kExitOk;
}

}  // namespace

int RunReset(Session& session, const Args& args) {
  const int sources = args.Has("seed") + args.Has("scenario") + args.Has("scenario-path") +
                      args.Has("default");
  if (sources > 1) {
    throw UsageError("reset: give at most one of --seed, --scenario, --scenario-path, --default");
  }
  v1::ResetRequest request;
  if (args.Has("seed")) {
    request.set_generated_seed(static_cast<uint32_t>(args.Integer("seed", 0, 0, UINT32_MAX)));
  } else if (auto file = args.Get("scenario")) {
    request.set_scenario_json(ReadFile(*file));
  } else if (auto path = args.Get("scenario-path")) {
    request.set_scenario_path(*path);
  } else if (args.Has("default")) {
    request.set_default_house(true);
  }
  request.set_cancel_mission(args.Has("cancel-mission"));
  if (auto mode = args.Get("mode")) request.set_localization_mode(ParseMode(*mode));
  if (args.Has("lidar-noise")) {
    request.mutable_noise()->set_lidar_range_stddev(args.Number("lidar-noise", 0));
  }
  if (args.Has("wheel-slip")) request.mutable_noise()->set_wheel_slip(args.Number("wheel-slip", 0));
  if (args.Has("depth-noise")) {
    request.mutable_noise()->set_depth_stddev(args.Number("depth-noise", 0));
  }
  if (args.Has("noise-seed")) {
    request.mutable_noise()->set_seed(
        static_cast<uint32_t>(args.Integer("noise-seed", 0, 0, UINT32_MAX)));
  }
  auto response = Unary(session, "Reset", session.simulation(), &Stub::Reset, request);
  if (session.options().json) {
    session.PrintJson(response);
  } else {
    session.PrintText("reset done\n" + FormatStatus(response.status()));
  }
  return kExitOk;
}

int RunSpeed(Session& session, const Args& args) {
  v1::SetSpeedRequest request;
  request.set_speed(args.NumberAt(0, "speed"));
  return PrintStatus(session, Unary(session, "SetSpeed", session.simulation(), &Stub::SetSpeed,
                                    request));
}

int RunPause(Session& session, const Args&) {
  return PrintStatus(session, Unary(session, "Pause", session.simulation(), &Stub::Pause,
                                    v1::PauseRequest()));
}

int RunResume(Session& session, const Args&) {
  return PrintStatus(session, Unary(session, "Resume", session.simulation(), &Stub::Resume,
                                    v1::ResumeRequest()));
}

int RunStatus(Session& session, const Args&) {
  return PrintStatus(session, Unary(session, "GetStatus", session.simulation(),
                                    &Stub::GetStatus, v1::GetStatusRequest()));
}

int RunTruth(Session& session, const Args&) {
  auto truth = Unary(session, "GetGroundTruth", session.simulation(), &Stub::GetGroundTruth,
                     v1::GetGroundTruthRequest());
  session.Print(truth, FormatTruth);
  return kExitOk;
}

int RunHealth(Session& session, const Args& args) {
  grpc::health::v1::HealthCheckRequest request;
  if (!args.positionals().empty()) request.set_service(args.positionals()[0]);
  // With --wait, retry until SERVING (a server that is still starting says UNAVAILABLE).
  const double wait = args.Number("wait", 0.0);
  if (wait < 0 || wait > 3600) throw UsageError("--wait must be in [0, 3600] s");
  const auto give_up = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long long>(wait * 1000));
  grpc::health::v1::HealthCheckResponse response;
  while (true) {
    try {
      response = Unary(session, "Health.Check", session.health(),
                       &grpc::health::v1::Health::Stub::Check, request);
      if (response.status() == grpc::health::v1::HealthCheckResponse::SERVING) break;
    } catch (const RpcError& error) {
      if (error.status().error_code() != grpc::StatusCode::UNAVAILABLE ||
          std::chrono::steady_clock::now() >= give_up) {
        throw;
      }
    }
    if (std::chrono::steady_clock::now() >= give_up) break;
    if (session.interrupts().SleepFor(std::chrono::milliseconds(200))) break;
  }
  session.Print(response, [](const grpc::health::v1::HealthCheckResponse& r) {
    return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(r.status());
  });
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kExitOk
                                                                              : kExitFailure;
}

}  // namespace youbot::ctl
