#include "server/api/grpc_server.h"

#include <chrono>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>

namespace youbot::server::api {
namespace {
std::string HostPort(const std::string& host, int port) {
  if (host.find(':') != std::string::npos && host.front() != '[')
    return "[" + host + "]:" + std::to_string(port);
  return host + ":" + std::to_string(port);
}
}  // namespace

GrpcServer::GrpcServer(SimRunner& runner, Hub& hub, MissionRunner& missions,
                       GrpcServerOptions options)
    : options_(std::move(options)),
      streams_(options_.max_streams),
      ctx_{runner, hub, missions, TokenAuth(options_.token), options_.default_scenario_path,
           options_.scenario_roots, streams_},
      simulation_(ctx_),
      robot_(ctx_),
      mission_(ctx_),
      map_(ctx_) {}

GrpcServer::~GrpcServer() { Shutdown(); }

bool GrpcServer::Start(std::string* error) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!options_.tls_cert_pem.empty() || !options_.tls_key_pem.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({options_.tls_key_pem, options_.tls_cert_pem});
    credentials = grpc::SslServerCredentials(ssl);
  }
  builder.AddListeningPort(HostPort(options_.bind, options_.port), credentials, &port_);
  builder.RegisterService(&simulation_);
  builder.RegisterService(&robot_);
  builder.RegisterService(&mission_);
  builder.RegisterService(&map_);
  grpc::ResourceQuota quota("youbot-server");
  quota.SetMaxThreads(options_.max_threads);
  builder.SetResourceQuota(quota);
  // Room for a 4 MiB scenario_json plus framing, so oversize gets our own message.
  builder.SetMaxReceiveMessageSize(6 * 1024 * 1024);
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    *error = "cannot listen for gRPC on " + HostPort(options_.bind, options_.port) +
             (options_.tls_cert_pem.empty()
                  ? " (port in use or bad --bind address?)"
                  : " (port in use, bad --bind address, or --tls-cert/--tls-key not a matching PEM pair?)");
    server_.reset();
    return false;
  }
  if (auto* health = server_->GetHealthCheckService()) health->SetServingStatus(true);
  return true;
}

std::string GrpcServer::address() const { return HostPort(options_.bind, port_); }

void GrpcServer::Shutdown() {
  if (!server_) return;
  if (auto* health = server_->GetHealthCheckService()) health->SetServingStatus(false);
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  server_->Wait();
  server_.reset();
}

}  // namespace youbot::server::api
