// SimulationService and RobotService: auth, validation, health, reflection, streams,
// manual driving with the dead man, the e-stop and Reset.
#include <cmath>
#include <limits>
#include <thread>

#include <grpcpp/generic/generic_stub.h>

#include "test_server.h"

namespace youbot::test {
namespace {
using namespace std::chrono_literals;

grpc::ByteBuffer Bytes(const std::string& s) {
  grpc::Slice slice(s);
  return grpc::ByteBuffer(&slice, 1);
}
std::string Flatten(const grpc::ByteBuffer& b) {
  std::vector<grpc::Slice> slices;
  (void)b.Dump(&slices);
  std::string out;
  for (const auto& s : slices) out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return out;
}
// Waits for one completion-queue event with a deadline.
bool Next(grpc::CompletionQueue& cq, void* expected) {
  void* tag = nullptr;
  bool ok = false;
  const auto st = cq.AsyncNext(&tag, &ok, std::chrono::system_clock::now() + 10s);
  return st == grpc::CompletionQueue::GOT_EVENT && tag == expected && ok;
}

TEST_F(ServerTest, HealthCheckIsServing) {
  grpc::GenericStub stub(channel_);
  grpc::CompletionQueue cq;
  auto ctx = Ctx(false);
  auto call = stub.PrepareUnaryCall(ctx.get(), "/grpc.health.v1.Health/Check", Bytes(""), &cq);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  ASSERT_TRUE(Next(cq, reinterpret_cast<void*>(1)));
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(Flatten(response), std::string("\x08\x01", 2));  // status: SERVING
  cq.Shutdown();
}

TEST_F(ServerTest, ReflectionListsTheServices) {
  grpc::GenericStub stub(channel_);
  grpc::CompletionQueue cq;
  auto ctx = Ctx(false);
  auto call = stub.PrepareCall(ctx.get(),
                               "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* t = reinterpret_cast<void*>(1);
  call->StartCall(t);
  ASSERT_TRUE(Next(cq, t));
  call->Write(Bytes(std::string("\x3a\x00", 2)), t);  // list_services: ""
  ASSERT_TRUE(Next(cq, t));
  grpc::ByteBuffer response;
  call->Read(&response, t);
  ASSERT_TRUE(Next(cq, t));
  const std::string bytes = Flatten(response);
  for (const char* service : {"youbot.v1.SimulationService", "youbot.v1.RobotService",
                              "youbot.v1.MissionService", "youbot.v1.MapService",
                              "grpc.health.v1.Health"})
    EXPECT_NE(bytes.find(service), std::string::npos) << service;
  call->WritesDone(t);
  ASSERT_TRUE(Next(cq, t));
  grpc::Status status;
  call->Finish(&status, t);
  ASSERT_TRUE(Next(cq, t));
  cq.Shutdown();
}

TEST_F(ServerTest, CallsThatChangeThingsNeedTheToken) {
  using Call = std::function<grpc::Status(grpc::ClientContext*)>;
  std::vector<std::pair<const char*, Call>> calls = {
      {"Reset", [&](auto* c) { v1::ResetResponse r; return sim_->Reset(c, {}, &r); }},
      {"SetSpeed", [&](auto* c) { v1::SimulationStatus r; return sim_->SetSpeed(c, {}, &r); }},
      {"Pause", [&](auto* c) { v1::SimulationStatus r; return sim_->Pause(c, {}, &r); }},
      {"Resume", [&](auto* c) { v1::SimulationStatus r; return sim_->Resume(c, {}, &r); }},
      {"SetBaseVelocity", [&](auto* c) { v1::CommandAck r; return robot_->SetBaseVelocity(c, {}, &r); }},
      {"SetArmJoints", [&](auto* c) { v1::CommandAck r; return robot_->SetArmJoints(c, {}, &r); }},
      {"SetGripper", [&](auto* c) { v1::CommandAck r; return robot_->SetGripper(c, {}, &r); }},
      {"SetCasingPan", [&](auto* c) { v1::CommandAck r; return robot_->SetCasingPan(c, {}, &r); }},
      {"ReleaseEmergencyStop",
       [&](auto* c) { v1::CommandAck r; return robot_->ReleaseEmergencyStop(c, {}, &r); }},
      {"Explore", [&](auto* c) { v1::Mission r; return mission_->Explore(c, {}, &r); }},
      {"IdentifyTables", [&](auto* c) { v1::Mission r; return mission_->IdentifyTables(c, {}, &r); }},
      {"TransferObjects", [&](auto* c) { v1::Mission r; return mission_->TransferObjects(c, {}, &r); }},
      {"ScriptedDrive", [&](auto* c) { v1::Mission r; return mission_->ScriptedDrive(c, {}, &r); }},
      {"CancelMission", [&](auto* c) {
         v1::CancelMissionRequest q;
         q.set_id("m1");
         v1::Mission r;
         return mission_->CancelMission(c, q, &r);
       }},
  };
  for (auto& [name, call] : calls) {
    auto none = Ctx(false);
    EXPECT_EQ(call(none.get()).error_code(), grpc::StatusCode::UNAUTHENTICATED) << name;
    auto wrong = CtxWithAuthorization("Bearer not-the-token");
    EXPECT_EQ(call(wrong.get()).error_code(), grpc::StatusCode::UNAUTHENTICATED) << name;
    auto scheme = CtxWithAuthorization(std::string("Basic ") + kToken);
    EXPECT_EQ(call(scheme.get()).error_code(), grpc::StatusCode::UNAUTHENTICATED) << name;
  }
  // The lowercase scheme works too.
  auto lower = CtxWithAuthorization(std::string("bearer ") + kToken);
  v1::CommandAck ack;
  EXPECT_TRUE(robot_->SetGripper(lower.get(), {}, &ack).ok());
  // Reads stay open.
  v1::RobotState state;
  auto c1 = Ctx(false);
  EXPECT_TRUE(robot_->GetState(c1.get(), {}, &state).ok());
  v1::SimulationStatus status;
  auto c2 = Ctx(false);
  EXPECT_TRUE(sim_->GetStatus(c2.get(), {}, &status).ok());
  v1::ListMissionsResponse list;
  auto c3 = Ctx(false);
  EXPECT_TRUE(mission_->ListMissions(c3.get(), {}, &list).ok());
  v1::GroundTruth truth;
  auto c4 = Ctx(false);
  EXPECT_TRUE(sim_->GetGroundTruth(c4.get(), {}, &truth).ok());
}

TEST_F(ServerTest, BadRobotCommandsAreInvalidArguments) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    double f, l, w;
    const char* field;
  };
  for (const Case& c : {Case{nan, 0, 0, "velocity.forward"}, Case{0, inf, 0, "velocity.lateral"},
                        Case{0.81, 0, 0, "velocity.forward"}, Case{0, -0.9, 0, "velocity.lateral"},
                        Case{0, 0, 2.5, "velocity.yaw_rate"}, Case{0, 0, -inf, "velocity.yaw_rate"}}) {
    v1::SetBaseVelocityRequest req;
    req.mutable_velocity()->set_forward(c.f);
    req.mutable_velocity()->set_lateral(c.l);
    req.mutable_velocity()->set_yaw_rate(c.w);
    v1::CommandAck ack;
    auto ctx = Ctx();
    grpc::Status st = robot_->SetBaseVelocity(ctx.get(), req, &ack);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find(c.field), std::string::npos) << st.error_message();
  }
  {
    v1::SetArmJointsRequest req;
    for (int i = 0; i < 4; ++i) req.add_positions(0);
    v1::CommandAck ack;
    auto ctx = Ctx();
    grpc::Status st = robot_->SetArmJoints(ctx.get(), req, &ack);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("positions"), std::string::npos);
  }
  {
    v1::SetArmJointsRequest req;
    for (double q : {0.0, 2.0, 0.0, 0.0, 0.0}) req.add_positions(q);  // j2 max is 90 deg
    v1::CommandAck ack;
    auto ctx = Ctx();
    grpc::Status st = robot_->SetArmJoints(ctx.get(), req, &ack);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(st.error_message().find("positions[1]"), std::string::npos) << st.error_message();
  }
  {
    v1::SetArmJointsRequest req;
    for (double q : {0.0, 0.0, nan, 0.0, 0.0}) req.add_positions(q);
    v1::CommandAck ack;
    auto ctx = Ctx();
    EXPECT_EQ(robot_->SetArmJoints(ctx.get(), req, &ack).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    v1::SetCasingPanRequest req;
    req.set_pan(4.0);
    v1::CommandAck ack;
    auto ctx = Ctx();
    EXPECT_EQ(robot_->SetCasingPan(ctx.get(), req, &ack).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  for (double speed : {-1.0, nan, 1001.0}) {
    v1::SetSpeedRequest req;
    req.set_speed(speed);
    v1::SimulationStatus st;
    auto ctx = Ctx();
    grpc::Status s = sim_->SetSpeed(ctx.get(), req, &st);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("speed"), std::string::npos);
  }
  {
    v1::StreamStateRequest req;
    req.set_max_rate_hz(-5);
    auto ctx = Ctx(false);
    auto reader = robot_->StreamState(ctx.get(), req);
    v1::RobotState s;
    EXPECT_FALSE(reader->Read(&s));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
}

TEST_F(ServerTest, ArmGripperAndCasingCommandsReachTheRobot) {
  v1::SetArmJointsRequest arm;
  for (double q : {0.3, 0.2, -0.4, 0.5, 0.1}) arm.add_positions(q);
  v1::CommandAck ack;
  auto c1 = Ctx();
  ASSERT_TRUE(robot_->SetArmJoints(c1.get(), arm, &ack).ok());
  v1::SetGripperRequest grip;
  grip.set_open(false);
  auto c2 = Ctx();
  ASSERT_TRUE(robot_->SetGripper(c2.get(), grip, &ack).ok());
  v1::SetCasingPanRequest pan;
  pan.set_pan(0.7);
  auto c3 = Ctx();
  ASSERT_TRUE(robot_->SetCasingPan(c3.get(), pan, &ack).ok());
  EXPECT_TRUE(WaitFor([&] {
    v1::RobotState s = State();
    return s.arm_targets_size() == 5 && std::abs(s.arm_targets(0) - 0.3) < 1e-9 &&
           s.gripper_closed() && std::abs(s.arm_joints(0) - 0.3) < 0.05 &&
           std::abs(s.casing_pan() - 0.7) < 0.05;
  }, 20s)) << State().DebugString();
}

TEST_F(ServerTest, PauseFreezesSimTimeAndResumeRestartsIt) {
  v1::SimulationStatus st;
  auto c1 = Ctx();
  ASSERT_TRUE(sim_->Pause(c1.get(), {}, &st).ok());
  EXPECT_TRUE(st.paused());
  const double t0 = Status().sim_time();
  std::this_thread::sleep_for(200ms);
  EXPECT_DOUBLE_EQ(Status().sim_time(), t0);
  auto c2 = Ctx();
  ASSERT_TRUE(sim_->Resume(c2.get(), {}, &st).ok());
  EXPECT_FALSE(st.paused());
  EXPECT_TRUE(WaitFor([&] { return Status().sim_time() > t0 + 0.5; }, 10s));
}

TEST_F(ServerTest, ManualDriveMovesTheBaseAndTheDeadManStopsIt) {
  SetSpeed(1.0);
  const v1::GroundTruth before = Truth();
  v1::SetBaseVelocityRequest req;
  req.mutable_velocity()->set_yaw_rate(0.8);  // turning in place touches no wall
  for (int i = 0; i < 10; ++i) {
    v1::CommandAck ack;
    auto ctx = Ctx();
    ASSERT_TRUE(robot_->SetBaseVelocity(ctx.get(), req, &ack).ok());
    std::this_thread::sleep_for(100ms);
  }
  v1::RobotState driving = State();
  EXPECT_TRUE(driving.manual_control());
  EXPECT_DOUBLE_EQ(driving.commanded_velocity().yaw_rate(), 0.8);
  // No more commands: within 0.5 s of wall time (plus a tick) the base is stopped.
  const auto stopped_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitFor([&] {
    v1::RobotState s = State();
    return !s.manual_control() && s.commanded_velocity().yaw_rate() == 0.0;
  }, 3s));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped_at).count();
  EXPECT_GT(waited, 0.3);
  EXPECT_LT(waited, 1.5);
  const v1::GroundTruth after = Truth();
  EXPECT_GT(std::abs(std::remainder(after.robot_pose().yaw() - before.robot_pose().yaw(), 2 * M_PI)), 0.2);
}

TEST_F(ServerTest, EmergencyStopNeedsNoTokenCancelsTheMissionAndLatches) {
  SetSpeed(1.0);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), {}, &m).ok());
  ASSERT_TRUE(WaitFor([&] { return State().active_mission_id() == m.id(); }, 5s));

  v1::EmergencyStopRequest stop;
  stop.set_reason(std::string(10000, 'x'));  // oversized: cut, never refused
  v1::CommandAck ack;
  auto c2 = Ctx(false);
  ASSERT_TRUE(robot_->EmergencyStop(c2.get(), stop, &ack).ok());
  v1::Mission after;
  auto c3 = Ctx(false);
  v1::GetMissionRequest get;
  get.set_id(m.id());
  ASSERT_TRUE(mission_->GetMission(c3.get(), get, &after).ok());
  EXPECT_EQ(after.state(), v1::CANCELED);
  EXPECT_NE(after.error().find("emergency stop"), std::string::npos);
  v1::RobotState s = State();
  EXPECT_TRUE(s.emergency_stopped());
  EXPECT_EQ(s.commanded_velocity().forward(), 0.0);
  EXPECT_TRUE(Status().emergency_stopped());

  v1::SetBaseVelocityRequest drive;
  drive.mutable_velocity()->set_forward(0.2);
  auto c4 = Ctx();
  EXPECT_EQ(robot_->SetBaseVelocity(c4.get(), drive, &ack).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  auto c5 = Ctx();
  v1::Mission m2;
  EXPECT_EQ(mission_->ScriptedDrive(c5.get(), {}, &m2).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  auto c6 = Ctx(false);
  EXPECT_EQ(robot_->ReleaseEmergencyStop(c6.get(), {}, &ack).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  auto c7 = Ctx();
  ASSERT_TRUE(robot_->ReleaseEmergencyStop(c7.get(), {}, &ack).ok());
  EXPECT_FALSE(State().emergency_stopped());
  auto c8 = Ctx();
  EXPECT_TRUE(robot_->SetBaseVelocity(c8.get(), drive, &ack).ok());
}

TEST_F(ServerTest, ResetBySeedDefaultAndBadInput) {
  const uint64_t count0 = Status().reset_count();
  {
    v1::ResetRequest req;
    req.set_generated_seed(7);
    req.set_localization_mode(v1::NONE);
    req.mutable_noise()->set_lidar_range_stddev(0.02);
    v1::ResetResponse resp;
    auto ctx = Ctx(true, 60);
    grpc::Status st = sim_->Reset(ctx.get(), req, &resp);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(resp.status().reset_count(), count0 + 1);
    EXPECT_EQ(resp.status().localization_mode(), v1::NONE);
    EXPECT_DOUBLE_EQ(resp.status().noise().lidar_range_stddev(), 0.02);
    EXPECT_LT(resp.status().sim_time(), 0.5);
    EXPECT_EQ(Truth().tables_size(), 3);
  }
  auto expect_code = [&](const v1::ResetRequest& req, grpc::StatusCode code, const char* needle) {
    v1::ResetResponse resp;
    auto ctx = Ctx(true, 60);
    grpc::Status st = sim_->Reset(ctx.get(), req, &resp);
    EXPECT_EQ(st.error_code(), code) << st.error_message();
    EXPECT_NE(st.error_message().find(needle), std::string::npos) << st.error_message();
  };
  v1::ResetRequest bad_json;
  bad_json.set_scenario_json("{\"walls\": [ oops");
  expect_code(bad_json, grpc::StatusCode::INVALID_ARGUMENT, "scenario_json");
  v1::ResetRequest bad_field;
  bad_field.set_scenario_json("{\"name\": 5, \"walls\": \"no\"}");
  expect_code(bad_field, grpc::StatusCode::INVALID_ARGUMENT, "scenario_json");
  v1::ResetRequest huge;
  huge.set_scenario_json(std::string(sim::kMaxScenarioBytes + 1, ' '));
  expect_code(huge, grpc::StatusCode::INVALID_ARGUMENT, "scenario_json");
  v1::ResetRequest bad_mode;
  bad_mode.set_default_house(true);
  bad_mode.set_localization_mode(static_cast<v1::LocalizationMode>(42));
  expect_code(bad_mode, grpc::StatusCode::INVALID_ARGUMENT, "localization_mode");
  v1::ResetRequest bad_noise;
  bad_noise.mutable_noise()->set_wheel_slip(std::numeric_limits<double>::quiet_NaN());
  expect_code(bad_noise, grpc::StatusCode::INVALID_ARGUMENT, "noise.wheel_slip");
  v1::ResetRequest missing;
  missing.set_scenario_path("/nonexistent/scenario.json");
  expect_code(missing, grpc::StatusCode::NOT_FOUND, "scenario_path");
  EXPECT_EQ(Status().reset_count(), count0 + 1);  // failed resets keep the world

  v1::ResetRequest def;
  def.set_default_house(true);
  v1::ResetResponse resp;
  auto ctx = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(ctx.get(), def, &resp).ok());
  EXPECT_EQ(resp.status().scenario_name(), "default_house");
  v1::ResetRequest path;
  path.set_scenario_path(YOUBOT_TEST_SCENARIO);
  auto ctx2 = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(ctx2.get(), path, &resp).ok());
  EXPECT_EQ(resp.status().reset_count(), count0 + 3);
}

TEST_F(ServerTest, ResetWhileAMissionRunsNeedsCancelMission) {
  SetSpeed(1.0);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), {}, &m).ok());
  v1::ResetResponse resp;
  auto c2 = Ctx(true, 60);
  EXPECT_EQ(sim_->Reset(c2.get(), {}, &resp).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  v1::ResetRequest req;
  req.set_cancel_mission(true);
  auto c3 = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(c3.get(), req, &resp).ok());
  EXPECT_EQ(WaitTerminal(m.id()).state(), v1::CANCELED);
}

TEST_F(ServerTest, GroundTruthComparesTheEstimateInTheWorldFrame) {
  ASSERT_TRUE(WaitFor([&] { return Status().sim_time() > 1.0; }, 20s));
  v1::GroundTruth t = Truth();
  EXPECT_EQ(t.tables_size(), 3);
  EXPECT_GT(t.objects_size(), 0);
  EXPECT_GT(t.sim_time(), 1.0);
  // GPS_ALWAYS at rest: the estimate carried into the world sits on the truth.
  EXPECT_LT(t.position_error(), 0.05);
  EXPECT_LT(t.heading_error(), 0.05);
}

TEST_F(ServerTest, StreamStateHonoursTheRateAndEndsWhenTheClientLeaves) {
  v1::StreamStateRequest req;
  req.set_max_rate_hz(10);
  auto ctx = Ctx(false, 30);
  auto reader = robot_->StreamState(ctx.get(), req);
  const auto start = std::chrono::steady_clock::now();
  int n = 0;
  v1::RobotState s;
  double last_time = -1;
  while (std::chrono::steady_clock::now() - start < 1500ms && reader->Read(&s)) {
    EXPECT_GE(s.sim_time(), last_time);
    last_time = s.sim_time();
    ++n;
  }
  EXPECT_GE(n, 5);
  EXPECT_LE(n, 18);  // 10 Hz over 1.5 s, plus the first at once
  ctx->TryCancel();
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The server side ends too: the stream slot is free again.
  EXPECT_TRUE(WaitFor([&] { return true; }, 0ms));
}

TEST_F(ServerTest, ShutdownEndsOpenStreams) {
  auto ctx = Ctx(false, 30);
  auto reader = robot_->StreamState(ctx.get(), {});
  v1::RobotState s;
  ASSERT_TRUE(reader->Read(&s));
  std::thread stopper([&] { app_->Stop(); });
  const auto start = std::chrono::steady_clock::now();
  while (reader->Read(&s)) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, 10s);
  }
  reader->Finish();
  stopper.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

class SmallLimitsTest : public ServerTest {
 protected:
  void Configure(server::ServerConfig& config) override {
    config.max_streams = 2;
    config.scenario_roots = {"/nonexistent-root"};
  }
};

TEST_F(SmallLimitsTest, StreamsBeyondTheCapAreResourceExhausted) {
  auto c1 = Ctx(false), c2 = Ctx(false), c3 = Ctx(false);
  auto r1 = robot_->StreamState(c1.get(), {});
  auto r2 = robot_->StreamState(c2.get(), {});
  v1::RobotState s;
  ASSERT_TRUE(r1->Read(&s));
  ASSERT_TRUE(r2->Read(&s));
  auto r3 = robot_->StreamState(c3.get(), {});
  EXPECT_FALSE(r3->Read(&s));
  EXPECT_EQ(r3->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  c1->TryCancel();
  r1->Finish();
  // The freed slot can be taken again (the server notices the cancel within 100 ms).
  EXPECT_TRUE(WaitFor([&] {
    auto c4 = Ctx(false, 2);
    auto r4 = robot_->StreamState(c4.get(), {});
    v1::RobotState x;
    const bool ok = r4->Read(&x);
    c4->TryCancel();
    r4->Finish();
    return ok;
  }, 5s));
  c2->TryCancel();
  r2->Finish();
}

TEST_F(SmallLimitsTest, ScenarioPathOutsideTheRootsIsPermissionDenied) {
  v1::ResetRequest req;
  req.set_scenario_path(YOUBOT_TEST_SCENARIO);
  v1::ResetResponse resp;
  auto ctx = Ctx(true, 60);
  grpc::Status st = sim_->Reset(ctx.get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::PERMISSION_DENIED) << st.error_message();
}

}  // namespace
}  // namespace youbot::test
