#include "server/api/services.h"
#include "server/api/stream_slot.h"

namespace youbot::server::api {
namespace {

grpc::Status ToAck(const Ack& ack, v1::CommandAck* resp) {
  if (!ack.status.ok()) return ack.status;
  resp->set_sim_time(ack.sim_time);
  resp->set_message(ack.message);
  return grpc::Status::OK;
}

}  // namespace

grpc::Status RobotServiceImpl::GetState(grpc::ServerContext*, const v1::GetStateRequest*,
                                        v1::RobotState* resp) {
  auto state = c_.hub.state.Get();
  if (!state) return {grpc::StatusCode::UNAVAILABLE, "the simulation is starting; retry"};
  *resp = *state;
  return grpc::Status::OK;
}

grpc::Status RobotServiceImpl::StreamState(grpc::ServerContext* ctx,
                                           const v1::StreamStateRequest* req,
                                           grpc::ServerWriter<v1::RobotState>* writer) {
  double rate = 0;
  if (auto s = StreamRate(req->max_rate_hz(), kStateRateDefault, kStateRateMax, &rate); !s.ok())
    return s;
  auto lease = c_.streams.Acquire();
  if (!lease.ok()) return c_.streams.Exhausted();
  return StreamSlot(c_.hub.state, c_.hub, rate, ctx, writer);
}

grpc::Status RobotServiceImpl::SetBaseVelocity(grpc::ServerContext* ctx,
                                               const v1::SetBaseVelocityRequest* req,
                                               v1::CommandAck* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  const auto& v = req->velocity();
  if (auto s = CheckRange("velocity.forward", v.forward(), -limits::kMaxLinearSpeed,
                          limits::kMaxLinearSpeed, "m/s");
      !s.ok())
    return s;
  if (auto s = CheckRange("velocity.lateral", v.lateral(), -limits::kMaxLinearSpeed,
                          limits::kMaxLinearSpeed, "m/s");
      !s.ok())
    return s;
  if (auto s = CheckRange("velocity.yaw_rate", v.yaw_rate(), -limits::kMaxYawRate,
                          limits::kMaxYawRate, "rad/s");
      !s.ok())
    return s;
  return ToAck(c_.runner.SetBaseVelocity({v.forward(), v.lateral(), v.yaw_rate()}), resp);
}

grpc::Status RobotServiceImpl::SetArmJoints(grpc::ServerContext* ctx,
                                            const v1::SetArmJointsRequest* req,
                                            v1::CommandAck* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (req->positions_size() != 5)
    return Invalid("positions must hold exactly 5 joint angles (j1..j5, rad); got " +
                   std::to_string(req->positions_size()));
  std::array<double, 5> q{};
  for (int i = 0; i < 5; ++i) {
    const std::string field = "positions[" + std::to_string(i) + "] (j" + std::to_string(i + 1) + ")";
    if (auto s = CheckRange(field, req->positions(i), limits::kArmMin[i], limits::kArmMax[i], "rad");
        !s.ok())
      return s;
    q[i] = req->positions(i);
  }
  return ToAck(c_.runner.SetArmJoints(q), resp);
}

grpc::Status RobotServiceImpl::SetGripper(grpc::ServerContext* ctx, const v1::SetGripperRequest* req,
                                          v1::CommandAck* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  return ToAck(c_.runner.SetGripper(req->open()), resp);
}

grpc::Status RobotServiceImpl::SetCasingPan(grpc::ServerContext* ctx,
                                            const v1::SetCasingPanRequest* req,
                                            v1::CommandAck* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRange("pan", req->pan(), -limits::kMaxCasingPan, limits::kMaxCasingPan, "rad");
      !s.ok())
    return s;
  return ToAck(c_.runner.SetCasingPan(req->pan()), resp);
}

grpc::Status RobotServiceImpl::EmergencyStop(grpc::ServerContext*,
                                             const v1::EmergencyStopRequest* req,
                                             v1::CommandAck* resp) {
  // Never refused: no token, and an oversized reason is cut rather than rejected.
  std::string reason = req->reason().substr(0, kMaxReasonBytes);
  if (reason.empty()) reason = "EmergencyStop RPC";
  return ToAck(c_.runner.EmergencyStop(reason), resp);
}

grpc::Status RobotServiceImpl::ReleaseEmergencyStop(grpc::ServerContext* ctx,
                                                    const v1::ReleaseEmergencyStopRequest*,
                                                    v1::CommandAck* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  return ToAck(c_.runner.ReleaseEmergencyStop(), resp);
}

}  // namespace youbot::server::api
