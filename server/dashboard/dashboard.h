// Dashboard: the Boost.Beast HTTP + WebSocket gateway, on its own io thread.
//
// With a certificate and key (DashboardOptions::tls_cert_pem/tls_key_pem) every
// connection is TLS (Beast ssl_stream over the TCP stream, TLS 1.2 or newer): the
// handshake, then HTTP and /ws as below (https:// and wss://); plaintext is refused.
//
// HTTP serves web/ (and /proto/*.proto), GET /api/status as JSON, and upgrades /ws.
// Each /ws viewer gets binary DashboardFrames: on connect the SceneModel, the history
// (trajectory, coverage, tick times and missions since the Reset), the status and the
// full map; then BodyPoses and RobotState (at most once per frame_period and
// state_period, sent within a poll period of the sim publishing them), the map when it
// changed (as the changed 32x32 tiles when the viewer has the version before, else the
// full grid), the status (4 Hz), mission changes and events (the sim's, and those
// ActivityEvents derives from the forwarded snapshots: mission transitions, replans, pose
// jumps, grasp phases; see history.h). Each frame is serialized once and shared by every
// viewer's queue. Every viewer has a latest-wins slot per
// frame kind, so a slow viewer skips frames; one whose write makes no progress for the
// stall timeout is dropped. The sim thread never waits for viewers: the gateway polls
// the Hub every 5 ms. Text frames are JSON commands (see commands.h), answered by
// CommandReply.
#ifndef YOUBOT_SERVER_DASHBOARD_DASHBOARD_H_
#define YOUBOT_SERVER_DASHBOARD_DASHBOARD_H_

#include <chrono>
#include <memory>
#include <string>

#include "server/missions/mission_runner.h"
#include "server/runtime/hub.h"
#include "server/runtime/sim_runner.h"

namespace youbot::server::dashboard {

struct DashboardOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;                  // 0 = pick a free port
  std::string web_root;             // the page's files
  std::string proto_root;           // served under /proto/
  std::string token;                // empty = commands need no token
  std::string default_scenario_path;
  // PEM certificate chain and private key: both set = HTTPS and WSS only (the same pair
  // as gRPC's --tls-cert/--tls-key); both empty = plain HTTP and WS.
  std::string tls_cert_pem;
  std::string tls_key_pem;
  size_t max_viewers = 128;
  size_t max_ws_message = 64 * 1024;  // bytes of one text command
  size_t max_header = 8 * 1024;       // bytes of an HTTP request header
  size_t max_body = 64 * 1024;        // bytes of an HTTP request body
  std::chrono::milliseconds stall_timeout{5000};
  std::chrono::milliseconds frame_period{20};  // poses at most 50 Hz
  std::chrono::milliseconds state_period{40};  // states (with the 684-ray scan) at most 25 Hz
};

class Dashboard {
 public:
  Dashboard(SimRunner& runner, Hub& hub, MissionRunner& missions, DashboardOptions options);
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  // Binds and starts the io thread; false with *error when it cannot listen.
  bool Start(std::string* error);
  int port() const;
  bool tls() const;  // serves HTTPS/WSS
  // Closes every connection and joins the threads. Idempotent.
  void Stop();

  struct Impl;  // the io-thread state, in dashboard.cc

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_DASHBOARD_H_
