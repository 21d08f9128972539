// ServerApp: the whole server in one object — Hub, MissionRunner, SimRunner, the gRPC
// server and the dashboard — started and stopped in the right order. main() and the
// in-process integration tests both use it.
#ifndef YOUBOT_SERVER_APP_SERVER_APP_H_
#define YOUBOT_SERVER_APP_SERVER_APP_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "server/api/grpc_server.h"
#include "server/dashboard/dashboard.h"
#include "server/missions/mission_runner.h"
#include "server/runtime/hub.h"
#include "server/runtime/sim_runner.h"

namespace youbot::server {

struct ServerConfig {
  std::string scenario_path;                 // the first world, unless seed is set
  std::optional<uint32_t> seed;              // a generated house instead
  std::optional<sim::LocalizationMode> mode; // overrides the scenario's mode
  double speed = 1.0;
  std::string bind = "127.0.0.1";
  int grpc_port = 50051;                     // 0 = pick a free port
  int http_port = 8080;                      // 0 = pick a free port; -1 = no dashboard
  std::string token;
  std::string tls_cert_pem;                  // PEM certificate chain; with tls_key_pem, gRPC serves TLS
  std::string tls_key_pem;
  std::string web_root;
  std::string proto_root;
  std::string default_scenario_path;         // ResetRequest.default_house
  std::vector<std::string> scenario_roots;
  double deadman_timeout = 0.5;              // s of wall time
  double map_period = 0.25;                  // s of wall time between map snapshots
  int max_streams = 64;                      // open gRPC streams/waits at once
};

class ServerApp {
 public:
  explicit ServerApp(ServerConfig config);
  ~ServerApp();
  ServerApp(const ServerApp&) = delete;
  ServerApp& operator=(const ServerApp&) = delete;

  // Loads the scenario, builds the world, starts the sim thread and both servers.
  bool Start(std::string* error);
  // Stops the robot, ends streams and joins every thread. Idempotent.
  void Stop();

  int grpc_port() const;
  int http_port() const;
  std::string grpc_address() const;  // "127.0.0.1:50051"

  Hub& hub() { return hub_; }
  MissionRunner& missions() { return missions_; }
  SimRunner& runner() { return *runner_; }

 private:
  ServerConfig config_;
  Hub hub_;
  MissionRunner missions_;
  std::unique_ptr<SimRunner> runner_;
  std::unique_ptr<api::GrpcServer> grpc_;
  std::unique_ptr<dashboard::Dashboard> dashboard_;
  bool started_ = false;
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_APP_SERVER_APP_H_
