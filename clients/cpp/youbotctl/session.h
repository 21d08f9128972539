// What every youbotctl command works with: the channel and stubs, the per-call context
// (bearer token, deadline), output in text or JSON, and the interrupt watcher.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_SESSION_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_SESSION_H_

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include "clients/cpp/youbotctl/interrupts.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "youbot/v1/map.grpc.pb.h"
#include "youbot/v1/mission.grpc.pb.h"
#include "youbot/v1/robot.grpc.pb.h"
#include "youbot/v1/simulation.grpc.pb.h"

namespace youbot::ctl {

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // an RPC failed, or a mission did not succeed
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInterrupted = 130;

// A failed RPC; youbotctl prints "CODE_NAME: message" and exits 1.
class RpcError : public std::runtime_error {
 public:
  RpcError(std::string_view rpc, const grpc::Status& status);
  const grpc::Status& status() const { return status_; }

 private:
  grpc::Status status_;
};

// "UNAUTHENTICATED" for grpc::StatusCode::UNAUTHENTICATED, and so on.
std::string_view StatusCodeName(grpc::StatusCode code);
// Throws RpcError when the status is not OK.
void Check(std::string_view rpc, const grpc::Status& status);

struct SessionOptions {
  std::string target = "127.0.0.1:50051";
  std::string token;
  std::string tls_ca_pem;  // non-empty: TLS, trusting this PEM CA/certificate
  bool tls = false;        // TLS with the system's CA roots (or tls_ca_pem)
  bool json = false;
  std::chrono::milliseconds deadline{30'000};  // for unary calls
};

class Session {
 public:
  Session(SessionOptions options, Interrupts& interrupts);

  // A fresh context carrying the token, with the unary deadline or none.
  std::unique_ptr<grpc::ClientContext> Context() const;
  std::unique_ptr<grpc::ClientContext> Context(std::chrono::milliseconds deadline) const;
  std::unique_ptr<grpc::ClientContext> StreamContext() const;

  v1::RobotService::Stub& robot() { return *robot_; }
  v1::SimulationService::Stub& simulation() { return *simulation_; }
  v1::MissionService::Stub& missions() { return *missions_; }
  v1::MapService::Stub& maps() { return *maps_; }
  grpc::health::v1::Health::Stub& health() { return *health_; }
  Interrupts& interrupts() { return interrupts_; }
  const SessionOptions& options() const { return options_; }

  // Prints a message: as one line of JSON with --json, else the text from `text`.
  template <typename Message, typename TextFn>
  void Print(const Message& message, TextFn&& text) const {
    if (options_.json) {
      PrintJson(message);
    } else {
      PrintText(text(message));
    }
  }
  void PrintJson(const google::protobuf::Message& message) const;
  void PrintText(const std::string& text) const;

 private:
  SessionOptions options_;
  Interrupts& interrupts_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::RobotService::Stub> robot_;
  std::unique_ptr<v1::SimulationService::Stub> simulation_;
  std::unique_ptr<v1::MissionService::Stub> missions_;
  std::unique_ptr<v1::MapService::Stub> maps_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
};

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_SESSION_H_
