#include "test_server.h"

#include <thread>

namespace youbot::test {

server::ServerConfig DefaultTestConfig() {
  server::ServerConfig c;
  c.scenario_path = YOUBOT_TEST_SCENARIO;
  c.default_scenario_path = YOUBOT_TEST_SCENARIO;
  c.web_root = YOUBOT_TEST_WEB_ROOT;
  c.proto_root = YOUBOT_TEST_PROTO_ROOT;
  c.speed = 0.0;
  c.grpc_port = 0;
  c.http_port = 0;
  c.token = kToken;
  return c;
}

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

void ServerTest::SetUp() {
  server::ServerConfig config = DefaultTestConfig();
  Configure(config);
  app_ = std::make_unique<server::ServerApp>(config);
  std::string error;
  ASSERT_TRUE(app_->Start(&error)) << error;
  channel_ = grpc::CreateChannel(app_->grpc_address(), grpc::InsecureChannelCredentials());
  ASSERT_TRUE(channel_->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10)));
  sim_ = v1::SimulationService::NewStub(channel_);
  robot_ = v1::RobotService::NewStub(channel_);
  mission_ = v1::MissionService::NewStub(channel_);
  map_ = v1::MapService::NewStub(channel_);
  // The first state is published at the first control tick.
  ASSERT_TRUE(WaitFor([&] { return app_->hub().state.Get() != nullptr; }, std::chrono::seconds(10)));
}

void ServerTest::TearDown() {
  if (app_) app_->Stop();
}

std::unique_ptr<grpc::ClientContext> ServerTest::Ctx(bool auth, double deadline_s) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(deadline_s * 1000)));
  if (auth) ctx->AddMetadata("authorization", std::string("Bearer ") + kToken);
  return ctx;
}

std::unique_ptr<grpc::ClientContext> ServerTest::CtxWithAuthorization(const std::string& value) {
  auto ctx = Ctx(false);
  ctx->AddMetadata("authorization", value);
  return ctx;
}

v1::RobotState ServerTest::State() {
  v1::RobotState s;
  auto ctx = Ctx(false);
  EXPECT_TRUE(robot_->GetState(ctx.get(), {}, &s).ok());
  return s;
}

v1::SimulationStatus ServerTest::Status() {
  v1::SimulationStatus s;
  auto ctx = Ctx(false);
  EXPECT_TRUE(sim_->GetStatus(ctx.get(), {}, &s).ok());
  return s;
}

v1::GroundTruth ServerTest::Truth() {
  v1::GroundTruth t;
  auto ctx = Ctx(false);
  EXPECT_TRUE(sim_->GetGroundTruth(ctx.get(), {}, &t).ok());
  return t;
}

void ServerTest::SetSpeed(double speed) {
  v1::SetSpeedRequest req;
  req.set_speed(speed);
  v1::SimulationStatus st;
  auto ctx = Ctx();
  ASSERT_TRUE(sim_->SetSpeed(ctx.get(), req, &st).ok());
  ASSERT_DOUBLE_EQ(st.speed(), speed);
}

v1::Mission ServerTest::WaitTerminal(const std::string& id, double timeout_s) {
  v1::WaitMissionRequest req;
  req.set_id(id);
  req.set_timeout(timeout_s);
  v1::Mission m;
  auto ctx = Ctx(false, timeout_s + 10);
  grpc::Status st = mission_->WaitMission(ctx.get(), req, &m);
  EXPECT_TRUE(st.ok()) << st.error_message();
  EXPECT_TRUE(server::IsTerminal(m.state())) << "mission " << id << " still "
                                             << v1::MissionState_Name(m.state());
  return m;
}

}  // namespace youbot::test
