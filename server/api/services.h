// The gRPC services: SimulationService, RobotService, MissionService and MapService.
//
// Handlers validate requests (INVALID_ARGUMENT naming the field), check the bearer token
// on calls that move the robot or change the sim, then post to the SimRunner or read the
// Hub's snapshots. They never touch the World.
#ifndef YOUBOT_SERVER_API_SERVICES_H_
#define YOUBOT_SERVER_API_SERVICES_H_

#include <string>
#include <vector>

#include "server/api/grpc_util.h"
#include "server/missions/mission_runner.h"
#include "server/runtime/hub.h"
#include "server/runtime/limits.h"
#include "server/runtime/sim_runner.h"
#include "server/runtime/token_auth.h"
#include "youbot/v1/map.grpc.pb.h"
#include "youbot/v1/mission.grpc.pb.h"
#include "youbot/v1/robot.grpc.pb.h"
#include "youbot/v1/simulation.grpc.pb.h"

namespace youbot::server::api {

// What every service needs. Outlives the services.
struct ApiContext {
  SimRunner& runner;
  Hub& hub;
  MissionRunner& missions;
  TokenAuth auth;
  std::string default_scenario_path;       // ResetRequest.default_house
  std::vector<std::string> scenario_roots;  // scenario_path must lie below one; empty = any
  StreamLimiter& streams;
};

class SimulationServiceImpl final : public v1::SimulationService::Service {
 public:
  explicit SimulationServiceImpl(ApiContext& ctx) : c_(ctx) {}
  grpc::Status Reset(grpc::ServerContext*, const v1::ResetRequest*, v1::ResetResponse*) override;
  grpc::Status SetSpeed(grpc::ServerContext*, const v1::SetSpeedRequest*,
                        v1::SimulationStatus*) override;
  grpc::Status Pause(grpc::ServerContext*, const v1::PauseRequest*, v1::SimulationStatus*) override;
  grpc::Status Resume(grpc::ServerContext*, const v1::ResumeRequest*,
                      v1::SimulationStatus*) override;
  grpc::Status GetStatus(grpc::ServerContext*, const v1::GetStatusRequest*,
                         v1::SimulationStatus*) override;
  grpc::Status GetGroundTruth(grpc::ServerContext*, const v1::GetGroundTruthRequest*,
                              v1::GroundTruth*) override;

 private:
  ApiContext& c_;
};

class RobotServiceImpl final : public v1::RobotService::Service {
 public:
  explicit RobotServiceImpl(ApiContext& ctx) : c_(ctx) {}
  grpc::Status GetState(grpc::ServerContext*, const v1::GetStateRequest*, v1::RobotState*) override;
  grpc::Status StreamState(grpc::ServerContext*, const v1::StreamStateRequest*,
                           grpc::ServerWriter<v1::RobotState>*) override;
  grpc::Status SetBaseVelocity(grpc::ServerContext*, const v1::SetBaseVelocityRequest*,
                               v1::CommandAck*) override;
  grpc::Status SetArmJoints(grpc::ServerContext*, const v1::SetArmJointsRequest*,
                            v1::CommandAck*) override;
  grpc::Status SetGripper(grpc::ServerContext*, const v1::SetGripperRequest*,
                          v1::CommandAck*) override;
  grpc::Status SetCasingPan(grpc::ServerContext*, const v1::SetCasingPanRequest*,
                            v1::CommandAck*) override;
  grpc::Status EmergencyStop(grpc::ServerContext*, const v1::EmergencyStopRequest*,
                             v1::CommandAck*) override;
  grpc::Status ReleaseEmergencyStop(grpc::ServerContext*, const v1::ReleaseEmergencyStopRequest*,
                                    v1::CommandAck*) override;

 private:
  ApiContext& c_;
};

class MissionServiceImpl final : public v1::MissionService::Service {
 public:
  explicit MissionServiceImpl(ApiContext& ctx) : c_(ctx) {}
  grpc::Status Explore(grpc::ServerContext*, const v1::ExploreRequest*, v1::Mission*) override;
  grpc::Status IdentifyTables(grpc::ServerContext*, const v1::IdentifyTablesRequest*,
                              v1::Mission*) override;
  grpc::Status TransferObjects(grpc::ServerContext*, const v1::TransferObjectsRequest*,
                               v1::Mission*) override;
  grpc::Status ScriptedDrive(grpc::ServerContext*, const v1::ScriptedDriveRequest*,
                             v1::Mission*) override;
  grpc::Status GetMission(grpc::ServerContext*, const v1::GetMissionRequest*,
                          v1::Mission*) override;
  grpc::Status ListMissions(grpc::ServerContext*, const v1::ListMissionsRequest*,
                            v1::ListMissionsResponse*) override;
  grpc::Status WatchMission(grpc::ServerContext*, const v1::WatchMissionRequest*,
                            grpc::ServerWriter<v1::Mission>*) override;
  grpc::Status WaitMission(grpc::ServerContext*, const v1::WaitMissionRequest*,
                           v1::Mission*) override;
  grpc::Status CancelMission(grpc::ServerContext*, const v1::CancelMissionRequest*,
                             v1::Mission*) override;

 private:
  ApiContext& c_;
};

class MapServiceImpl final : public v1::MapService::Service {
 public:
  explicit MapServiceImpl(ApiContext& ctx) : c_(ctx) {}
  grpc::Status GetMap(grpc::ServerContext*, const v1::GetMapRequest*, v1::MapSnapshot*) override;
  grpc::Status StreamMap(grpc::ServerContext*, const v1::StreamMapRequest*,
                         grpc::ServerWriter<v1::MapSnapshot>*) override;
  grpc::Status ExportMap(grpc::ServerContext*, const v1::ExportMapRequest*,
                         grpc::ServerWriter<v1::ExportMapChunk>*) override;
  grpc::Status ListTables(grpc::ServerContext*, const v1::ListTablesRequest*,
                          v1::ListTablesResponse*) override;

 private:
  ApiContext& c_;
};

// Limits of the API, shared with the dashboard and the docs.
inline constexpr double kStateRateDefault = 20.0, kStateRateMax = 100.0;
inline constexpr double kMapRateDefault = 2.0, kMapRateMax = 20.0;
inline constexpr double kWaitMissionMax = 600.0;       // s of wall time
inline constexpr size_t kMaxReasonBytes = 256;
inline constexpr size_t kMaxPathBytes = 4096;
inline constexpr size_t kExportChunkBytes = 64 * 1024;

}  // namespace youbot::server::api

#endif  // YOUBOT_SERVER_API_SERVICES_H_
