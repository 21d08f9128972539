#include "server/app/server_app.h"

#include "sim/scenario/generator.h"

namespace youbot::server {

ServerApp::ServerApp(ServerConfig config) : config_(std::move(config)) {}
ServerApp::~ServerApp() { Stop(); }

bool ServerApp::Start(std::string* error) {
  sim::Scenario scenario;
  if (config_.seed) {
    try {
      scenario = sim::GenerateHouse(*config_.seed);
    } catch (const std::exception& e) {
      *error = "cannot generate a house for --seed " + std::to_string(*config_.seed) + ": " + e.what();
      return false;
    }
  } else {
    sim::ScenarioResult r = sim::LoadScenarioFile(config_.scenario_path);
    if (!r.scenario) {
      *error = "cannot load --scenario '" + config_.scenario_path + "': " + r.error;
      return false;
    }
    scenario = std::move(*r.scenario);
  }
  if (config_.mode) scenario.localization = *config_.mode;

  SimRunnerOptions sim_options;
  sim_options.scenario = std::move(scenario);
  sim_options.speed = config_.speed;
  sim_options.deadman_timeout = config_.deadman_timeout;
  sim_options.map_period = config_.map_period;
  runner_ = std::make_unique<SimRunner>(hub_, missions_, std::move(sim_options));
  if (grpc::Status st = runner_->Start(); !st.ok()) {
    *error = "cannot build the world: " + st.error_message();
    return false;
  }

  api::GrpcServerOptions grpc_options;
  grpc_options.bind = config_.bind;
  grpc_options.port = config_.grpc_port;
  grpc_options.token = config_.token;
  grpc_options.tls_cert_pem = config_.tls_cert_pem;
  grpc_options.tls_key_pem = config_.tls_key_pem;
  grpc_options.default_scenario_path = config_.default_scenario_path;
  grpc_options.scenario_roots = config_.scenario_roots;
  grpc_options.max_streams = config_.max_streams;
  grpc_ = std::make_unique<api::GrpcServer>(*runner_, hub_, missions_, grpc_options);
  if (!grpc_->Start(error)) {
    Stop();
    return false;
  }

  if (config_.http_port >= 0) {
    dashboard::DashboardOptions dash;
    dash.bind = config_.bind;
    dash.port = config_.http_port;
    dash.web_root = config_.web_root;
    dash.proto_root = config_.proto_root;
    dash.token = config_.token;
    dash.tls_cert_pem = config_.tls_cert_pem;  // the same pair as gRPC: HTTPS and WSS
    dash.tls_key_pem = config_.tls_key_pem;
    dash.default_scenario_path = config_.default_scenario_path;
    dashboard_ = std::make_unique<dashboard::Dashboard>(*runner_, hub_, missions_, dash);
    if (!dashboard_->Start(error)) {
      Stop();
      return false;
    }
  }
  started_ = true;
  return true;
}

void ServerApp::Stop() {
  // Wake every waiter first so streams end, then stop the front ends, then the sim
  // (which leaves the robot with zero velocity).
  hub_.Close();
  missions_.Close();
  if (dashboard_) dashboard_->Stop();
  if (grpc_) grpc_->Shutdown();
  if (runner_) runner_->Stop();
  started_ = false;
}

int ServerApp::grpc_port() const { return grpc_ ? grpc_->port() : 0; }
int ServerApp::http_port() const { return dashboard_ ? dashboard_->port() : 0; }
std::string ServerApp::grpc_address() const { return grpc_ ? grpc_->address() : ""; }

}  // namespace youbot::server
