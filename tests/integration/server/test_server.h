// TestServer: a ServerApp on 127.0.0.1 with ephemeral ports at speed 0, plus stubs and
// bounded-wait helpers, for the server integration tests.
#ifndef YOUBOT_TESTS_INTEGRATION_SERVER_TEST_SERVER_H_
#define YOUBOT_TESTS_INTEGRATION_SERVER_TEST_SERVER_H_

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "server/app/server_app.h"
#include "youbot/v1/map.grpc.pb.h"
#include "youbot/v1/mission.grpc.pb.h"
#include "youbot/v1/robot.grpc.pb.h"
#include "youbot/v1/simulation.grpc.pb.h"

namespace youbot::test {

inline constexpr char kToken[] = "test-token-123";

server::ServerConfig DefaultTestConfig();

// Polls `pred` every 10 ms until it holds or `timeout` (wall) passes.
bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

class ServerTest : public ::testing::Test {
 protected:
  // Tests may change the config before SetUp via this hook.
  virtual void Configure(server::ServerConfig& config) {}
  void SetUp() override;
  void TearDown() override;

  // A client context with a 20 s deadline, with the token unless `auth` is false.
  std::unique_ptr<grpc::ClientContext> Ctx(bool auth = true, double deadline_s = 20.0);
  std::unique_ptr<grpc::ClientContext> CtxWithAuthorization(const std::string& value);

  v1::RobotState State();
  v1::SimulationStatus Status();
  v1::GroundTruth Truth();
  void SetSpeed(double speed);
  // Waits for mission `id` to be terminal; fails the test on timeout.
  v1::Mission WaitTerminal(const std::string& id, double timeout_s = 60.0);

  std::unique_ptr<server::ServerApp> app_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::SimulationService::Stub> sim_;
  std::unique_ptr<v1::RobotService::Stub> robot_;
  std::unique_ptr<v1::MissionService::Stub> mission_;
  std::unique_ptr<v1::MapService::Stub> map_;
};

}  // namespace youbot::test

#endif  // YOUBOT_TESTS_INTEGRATION_SERVER_TEST_SERVER_H_
