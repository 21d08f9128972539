// GrpcServer: hosts the four youbot services plus grpc.health.v1 and server reflection
// on one listening port (port 0 picks a free one).
#ifndef YOUBOT_SERVER_API_GRPC_SERVER_H_
#define YOUBOT_SERVER_API_GRPC_SERVER_H_

#include <memory>
#include <string>
#include <vector>

#include <grpcpp/server.h>

#include "server/api/grpc_util.h"
#include "server/api/services.h"

namespace youbot::server::api {

struct GrpcServerOptions {
  std::string bind = "127.0.0.1";
  int port = 50051;
  std::string token;                        // empty = no token needed
  std::string tls_cert_pem;                 // both set: TLS (grpc::SslServerCredentials)
  std::string tls_key_pem;
  std::string default_scenario_path;
  std::vector<std::string> scenario_roots;  // empty = any scenario_path
  int max_streams = 64;
  int max_threads = 256;
};

class GrpcServer {
 public:
  GrpcServer(SimRunner& runner, Hub& hub, MissionRunner& missions, GrpcServerOptions options);
  ~GrpcServer();
  GrpcServer(const GrpcServer&) = delete;
  GrpcServer& operator=(const GrpcServer&) = delete;

  // Binds and starts serving; false with *error when the port cannot be bound.
  bool Start(std::string* error);
  // The bound port (after Start).
  int port() const { return port_; }
  // "host:port" as clients dial it.
  std::string address() const;
  bool tls() const { return !options_.tls_cert_pem.empty(); }
  // Marks health NOT_SERVING, ends streams (the Hub must be closed first) and stops.
  void Shutdown();

 private:
  GrpcServerOptions options_;
  StreamLimiter streams_;
  ApiContext ctx_;
  SimulationServiceImpl simulation_;
  RobotServiceImpl robot_;
  MissionServiceImpl mission_;
  MapServiceImpl map_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace youbot::server::api

#endif  // YOUBOT_SERVER_API_GRPC_SERVER_H_
