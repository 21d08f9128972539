#include <filesystem>
#include <system_error>

#include "server/api/services.h"
#include "server/runtime/proto_convert.h"
#include "sim/scenario/generator.h"

namespace youbot::server::api {
namespace {

bool Below(const std::filesystem::path& path, const std::filesystem::path& root) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return false;
  const auto r = std::filesystem::weakly_canonical(root, ec);
  if (ec) return false;
  auto [pi, ri] = std::mismatch(p.begin(), p.end(), r.begin(), r.end());
  return ri == r.end();
}

grpc::Status CheckNoise(const v1::NoiseConfig& n) {
  if (n.has_lidar_range_stddev())
    if (auto s = CheckRange("noise.lidar_range_stddev", n.lidar_range_stddev(), 0, 1, "m"); !s.ok())
      return s;
  if (n.has_wheel_slip())
    if (auto s = CheckRange("noise.wheel_slip", n.wheel_slip(), 0, 1, "(relative)"); !s.ok())
      return s;
  if (n.has_depth_stddev())
    if (auto s = CheckRange("noise.depth_stddev", n.depth_stddev(), 0, 1, "m"); !s.ok()) return s;
  return grpc::Status::OK;
}

}  // namespace

grpc::Status SimulationServiceImpl::Reset(grpc::ServerContext* ctx, const v1::ResetRequest* req,
                                          v1::ResetResponse* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  ResetSpec spec;
  switch (req->source_case()) {
    case v1::ResetRequest::kScenarioPath: {
      const std::string& path = req->scenario_path();
      if (path.empty()) return Invalid("scenario_path is empty; give a scenario JSON file");
      if (auto s = CheckLength("scenario_path", path, kMaxPathBytes); !s.ok()) return s;
      if (!c_.scenario_roots.empty()) {
        bool allowed = false;
        for (const auto& root : c_.scenario_roots) allowed = allowed || Below(path, root);
        if (!allowed)
          return {grpc::StatusCode::PERMISSION_DENIED,
                  "scenario_path '" + path +
                      "' is outside the server's scenario folders (--scenario-root); use "
                      "scenario_json to send the document instead"};
      }
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec))
        return {grpc::StatusCode::NOT_FOUND,
                "scenario_path '" + path + "' is not a file on the server"};
      sim::ScenarioResult r = sim::LoadScenarioFile(path);
      if (!r.scenario) return Invalid("scenario_path '" + path + "': " + r.error);
      spec.scenario = std::move(*r.scenario);
      break;
    }
    case v1::ResetRequest::kScenarioJson: {
      if (req->scenario_json().size() > sim::kMaxScenarioBytes)
        return Invalid("scenario_json is " + std::to_string(req->scenario_json().size()) +
                       " bytes; at most " + std::to_string(sim::kMaxScenarioBytes) +
                       " are accepted");
      sim::ScenarioResult r = sim::ParseScenario(req->scenario_json());
      if (!r.scenario) return Invalid("scenario_json: " + r.error);
      spec.scenario = std::move(*r.scenario);
      break;
    }
    case v1::ResetRequest::kGeneratedSeed: {
      try {
        spec.scenario = sim::GenerateHouse(req->generated_seed());
      } catch (const std::exception& e) {
        return {grpc::StatusCode::INTERNAL,
                "the generator failed for seed " + std::to_string(req->generated_seed()) + ": " +
                    e.what() + "; try another seed"};
      }
      break;
    }
    case v1::ResetRequest::kDefaultHouse: {
      if (!req->default_house())
        return Invalid("default_house must be true when set; leave the source empty to "
                       "rebuild the current scenario");
      sim::ScenarioResult r = sim::LoadScenarioFile(c_.default_scenario_path);
      if (!r.scenario)
        return {grpc::StatusCode::FAILED_PRECONDITION,
                "the server's default scenario '" + c_.default_scenario_path +
                    "' cannot be loaded: " + r.error};
      spec.scenario = std::move(*r.scenario);
      break;
    }
    case v1::ResetRequest::SOURCE_NOT_SET:
      break;  // the current scenario again
  }
  if (req->localization_mode() != v1::LOCALIZATION_MODE_UNSPECIFIED) {
    auto mode = FromProto(req->localization_mode());
    if (!mode)
      return Invalid("localization_mode: unknown value " + std::to_string(req->localization_mode()) +
                     "; use GPS_ALWAYS, GPS_PERIODIC or NONE");
    spec.mode = mode;
  }
  if (auto s = CheckNoise(req->noise()); !s.ok()) return s;
  spec.noise = req->noise();
  spec.cancel_mission = req->cancel_mission();
  return c_.runner.Reset(std::move(spec), resp->mutable_status());
}

grpc::Status SimulationServiceImpl::SetSpeed(grpc::ServerContext* ctx,
                                             const v1::SetSpeedRequest* req,
                                             v1::SimulationStatus* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRange("speed", req->speed(), 0, limits::kMaxSimSpeed,
                          "(real-time factor; 0 = as fast as possible)");
      !s.ok())
    return s;
  return c_.runner.SetSpeed(req->speed(), resp);
}

grpc::Status SimulationServiceImpl::Pause(grpc::ServerContext* ctx, const v1::PauseRequest*,
                                          v1::SimulationStatus* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  return c_.runner.Pause(resp);
}

grpc::Status SimulationServiceImpl::Resume(grpc::ServerContext* ctx, const v1::ResumeRequest*,
                                           v1::SimulationStatus* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  return c_.runner.Resume(resp);
}

grpc::Status SimulationServiceImpl::GetStatus(grpc::ServerContext*, const v1::GetStatusRequest*,
                                              v1::SimulationStatus* resp) {
  auto status = c_.hub.status.Get();
  if (!status) return {grpc::StatusCode::UNAVAILABLE, "the simulation is starting; retry"};
  *resp = *status;
  resp->set_viewers(c_.hub.viewers.load());
  return grpc::Status::OK;
}

grpc::Status SimulationServiceImpl::GetGroundTruth(grpc::ServerContext*,
                                                   const v1::GetGroundTruthRequest*,
                                                   v1::GroundTruth* resp) {
  return c_.runner.GroundTruth(resp);
}

}  // namespace youbot::server::api
