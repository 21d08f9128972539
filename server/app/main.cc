// youbot-server: the simulated youBot, its autonomy, the gRPC API and the dashboard.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <pthread.h>

#include "server/app/flags.h"
#include "server/app/server_app.h"

int main(int argc, char** argv) {
  using youbot::server::FlagResult;
  const youbot::server::FlagDefaults defaults{YOUBOT_DEFAULT_SCENARIO, YOUBOT_WEB_ROOT,
                                              YOUBOT_PROTO_ROOT};
  FlagResult flags = youbot::server::ParseFlags(std::vector<std::string>(argv + 1, argv + argc), defaults);
  if (flags.outcome == FlagResult::Outcome::kHelp) {
    std::cout << youbot::server::Usage(defaults);
    return 0;
  }
  if (flags.outcome == FlagResult::Outcome::kError) {
    std::cerr << "youbot-server: " << flags.error << "\n(see youbot-server --help)\n";
    return 2;
  }

  // Block the stop signals in every thread; main waits for them below.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  youbot::server::ServerApp app(flags.config);
  std::string error;
  if (!app.Start(&error)) {
    std::cerr << "youbot-server: " << error << "\n";
    return 1;
  }
  std::cout << "gRPC listening on " << app.grpc_address()
            << (flags.config.tls_cert_pem.empty() ? "" : " (TLS)") << "\n";
  if (app.http_port() > 0) {
    std::string host = flags.config.bind;
    if (host.find(':') != std::string::npos) host = "[" + host + "]";
    std::cout << "Dashboard: " << (flags.config.tls_cert_pem.empty() ? "http" : "https") << "://" << host << ":" << app.http_port() << "/\n";
  }
  std::cout << std::flush;

  int signal = 0;
  sigwait(&stop_signals, &signal);
  std::cout << "youbot-server: " << (signal == SIGINT ? "SIGINT" : "SIGTERM")
            << ", stopping the robot and shutting down\n"
            << std::flush;
  app.Stop();
  return 0;
}
