// Dashboard gateway: static files, /api/status, path safety, limits, and the /ws stream
// (SceneModel, poses at rate, JSON commands with the token rule) with a Beast client.
#include <sys/socket.h>
#include <sys/time.h>

#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "server/dashboard/history.h"
#include "server/dashboard/map_tiles.h"
#include "test_server.h"
#include "youbot/v1/dashboard.pb.h"

namespace youbot::test {
namespace {
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;
namespace dashboard = server::dashboard;

void SetTimeouts(tcp::socket& s) {
  timeval tv{5, 0};
  setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

class DashboardTest : public ServerTest {
 protected:
  http::response<http::string_body> Request(http::verb verb, const std::string& target,
                                            const std::vector<std::pair<std::string, std::string>>& headers = {}) {
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(app_->http_port())});
    SetTimeouts(socket);
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1");
    for (const auto& [k, v] : headers) req.set(k, v);
    http::write(socket, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    beast::error_code ec;
    http::read(socket, buffer, res, ec);
    EXPECT_FALSE(ec) << target << ": " << ec.message();
    return res;
  }
};

TEST_F(DashboardTest, ServesFilesStatusAndRefusesBadPaths) {
  auto index = Request(http::verb::get, "/");
  EXPECT_EQ(index.result(), http::status::ok);
  EXPECT_NE(std::string(index[http::field::content_type]).find("text/html"), std::string::npos);
  auto proto = Request(http::verb::get, "/proto/youbot/v1/dashboard.proto");
  EXPECT_EQ(proto.result(), http::status::ok);
  EXPECT_NE(proto.body().find("DashboardFrame"), std::string::npos);
  auto status = Request(http::verb::get, "/api/status");
  ASSERT_EQ(status.result(), http::status::ok);
  EXPECT_EQ(std::string(status[http::field::content_type]), "application/json");
  auto json = nlohmann::json::parse(status.body(), nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << status.body();
  EXPECT_EQ(json["status"]["scenario_name"], "default_house");
  EXPECT_TRUE(json["state"].is_object());

  for (const char* bad : {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/js/%2e%2e/%2e%2e/CMakeLists.txt",
                          "/proto/../CMakeLists.txt", "/.git/config", "/nope.html", "/%00", "/a%zz"})
    EXPECT_EQ(Request(http::verb::get, bad).result(), http::status::not_found) << bad;
  EXPECT_EQ(Request(http::verb::post, "/api/status").result(), http::status::method_not_allowed);
  EXPECT_EQ(Request(http::verb::get, "/ws").result(), http::status::upgrade_required);
  EXPECT_EQ(Request(http::verb::get, "/big", {{"X-Filler", std::string(20000, 'a')}}).result(),
            http::status::request_header_fields_too_large);
  // Upgrades: only /ws, and only well-formed ones.
  EXPECT_EQ(Request(http::verb::get, "/other",
                    {{"Connection", "Upgrade"}, {"Upgrade", "websocket"},
                     {"Sec-WebSocket-Version", "13"}, {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}})
                .result(),
            http::status::not_found);
  EXPECT_EQ(Request(http::verb::get, "/ws", {{"Connection", "Upgrade"}, {"Upgrade", "websocket"}}).result(),
            http::status::bad_request);
}

class WsClient {
 public:
  explicit WsClient(int port) : ws_(ioc_) {
    tcp::socket& s = ws_.next_layer();
    s.connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    SetTimeouts(s);
    ws_.handshake("127.0.0.1", "/ws");
  }
  // Reads one frame; false on error/timeout. Binary frames are DashboardFrames.
  bool Read(v1::DashboardFrame* frame) {
    beast::flat_buffer buffer;
    beast::error_code ec;
    ws_.read(buffer, ec);
    if (ec) return false;
    return frame->ParseFromString(beast::buffers_to_string(buffer.data()));
  }
  void Send(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }
  // Reads until a reply arrives (bounded).
  std::optional<v1::CommandReply> Reply() {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    v1::DashboardFrame f;
    while (std::chrono::steady_clock::now() < deadline && Read(&f))
      if (f.has_reply()) return f.reply();
    return std::nullopt;
  }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
};

TEST_F(DashboardTest, WebSocketSendsSceneStatusAndPosesAtRate) {
  WsClient ws(app_->http_port());
  bool scene = false, status = false, state = false;
  int poses = 0;
  v1::DashboardFrame f;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline && !(scene && status && state && poses >= 3)) {
    ASSERT_TRUE(ws.Read(&f));
    if (f.has_scene()) {
      scene = true;
      EXPECT_GT(f.scene().body_names_size(), 1);
      EXPECT_GT(f.scene().geoms_size(), 1);
    }
    status = status || f.has_status();
    state = state || f.has_state();
    if (f.has_poses()) {
      ++poses;
      EXPECT_GT(f.publish_wall_time(), 1e9);
      EXPECT_EQ(f.poses().positions_size() % 3, 0);
    }
  }
  ASSERT_TRUE(scene && status && state && poses >= 3);
  // Pose rate over one second of wall time.
  poses = 0;
  int states = 0;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 1s) {
    ASSERT_TRUE(ws.Read(&f));
    poses += f.has_poses();
    states += f.has_state();
  }
  std::printf("[ measured ] dashboard: %d pose frames, %d state frames in 1 s\n", poses, states);
  EXPECT_GE(poses, 15);
  EXPECT_GE(states, 15);
  EXPECT_EQ(app_->hub().viewers.load(), 1u);
}

TEST_F(DashboardTest, WebSocketCommandsFollowTheTokenRule) {
  WsClient ws(app_->http_port());
  ws.Send(R"({"command": "set_speed", "speed": 1, "id": "a"})");
  auto r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->id(), "a");
  EXPECT_FALSE(r->ok());
  EXPECT_EQ(r->code(), "UNAUTHENTICATED");
  ws.Send(std::string(R"({"command": "set_speed", "speed": 1, "id": 7, "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok()) << r->message();
  EXPECT_EQ(r->id(), "7");
  EXPECT_DOUBLE_EQ(Status().speed(), 1.0);
  ws.Send(std::string(R"({"command": "set_speed", "speed": -3, "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), "INVALID_ARGUMENT");
  ws.Send("{not json");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), "INVALID_ARGUMENT");
  ws.Send(std::string(R"({"command": "fly", "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), "INVALID_ARGUMENT");

  // IdentifyTables is started from the page as through gRPC: it needs an explored map.
  ws.Send(std::string(R"({"command": "start_identify_tables", "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), "FAILED_PRECONDITION") << r->message();
  EXPECT_NE(r->message().find("explore_first"), std::string::npos) << r->message();

  // A scripted drive, then the e-stop without a token cancels it.
  ws.Send(std::string(R"({"command": "scripted_drive", "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->ok()) << r->message();
  ws.Send(R"({"command": "estop", "reason": "test"})");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok()) << r->message();
  EXPECT_TRUE(State().emergency_stopped());
  v1::ListMissionsResponse list;
  auto ctx = Ctx(false);
  ASSERT_TRUE(mission_->ListMissions(ctx.get(), {}, &list).ok());
  ASSERT_GE(list.missions_size(), 1);
  EXPECT_EQ(list.missions(0).state(), v1::CANCELED);
  ws.Send(R"({"command": "release_estop"})");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->code(), "UNAUTHENTICATED");
  ws.Send(std::string(R"({"command": "release_estop", "token": ")") + kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r && r->ok());

  // Reset by seed with a mode, from the page.
  const uint64_t count = Status().reset_count();
  ws.Send(std::string(R"({"command": "reset", "seed": 3, "mode": "gps_periodic", "cancel_mission": true, "token": ")") +
          kToken + "\"}");
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok()) << r->message();
  EXPECT_EQ(Status().reset_count(), count + 1);
  EXPECT_EQ(Status().localization_mode(), v1::GPS_PERIODIC);

  // An oversized text frame closes the connection.
  ws.Send(std::string(100 * 1024, ' '));
  v1::DashboardFrame f;
  bool closed = false;
  for (int i = 0; i < 2000 && !closed; ++i) closed = !ws.Read(&f);
  EXPECT_TRUE(closed);
}

// start_transfer_objects answers like MissionService.TransferObjects: bad fields are
// INVALID_ARGUMENT naming them, no tables is FAILED_PRECONDITION naming full_chain, and the
// full chain starts a TRANSFER_OBJECTS mission that cancel_mission ends.
TEST_F(DashboardTest, StartTransferObjectsChecksLikeTheRpc) {
  WsClient ws(app_->http_port());
  const std::string token = std::string(", \"token\": \"") + kToken + "\"}";
  struct Case {
    const char* fields;
    const char* code;
    const char* mentions;
  };
  const Case cases[] = {
      {R"("source": "EMPTY")", "INVALID_ARGUMENT", "source"},
      {R"("source": 3)", "INVALID_ARGUMENT", "source"},
      {R"("target": "HARD")", "INVALID_ARGUMENT", "target"},
      {R"("source_table_id": "tttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttt")",
       "INVALID_ARGUMENT", "source_table_id"},
      {R"("source": "easy", "target": "EMPTY")", "FAILED_PRECONDITION", "full_chain"},
      {R"("source": "HARD")", "FAILED_PRECONDITION", "IdentifyTables"},
  };
  for (const Case& c : cases) {
    ws.Send(std::string(R"({"command": "start_transfer_objects", )") + c.fields + token);
    auto r = ws.Reply();
    ASSERT_TRUE(r) << c.fields;
    EXPECT_EQ(r->code(), c.code) << c.fields << ": " << r->message();
    EXPECT_NE(r->message().find(c.mentions), std::string::npos) << c.fields << ": " << r->message();
  }
  // What the page's Transfer button sends (web/js/panel.js).
  ws.Send(std::string(R"({"command": "start_transfer_objects", "source": "EASY", "target": "EMPTY", )"
                      R"("full_chain": true, "request_id": "page-1")") + token);
  auto r = ws.Reply();
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->ok()) << r->message();
  v1::ListMissionsResponse list;
  auto ctx = Ctx(false);
  ASSERT_TRUE(mission_->ListMissions(ctx.get(), {}, &list).ok());
  ASSERT_EQ(list.missions_size(), 1);
  EXPECT_EQ(list.missions(0).kind(), v1::TRANSFER_OBJECTS);
  EXPECT_EQ(list.missions(0).request_id(), "page-1");
  ws.Send(std::string(R"({"command": "cancel_mission")") + token);
  r = ws.Reply();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok()) << r->message();
  EXPECT_EQ(WaitTerminal(list.missions(0).id()).state(), v1::CANCELED);
}

TEST_F(DashboardTest, AStalledViewerIsDroppedAndTheSimKeepsGoing) {
  // A viewer that never reads: its socket buffers fill, writes stall, it is dropped.
  net::io_context ioc;
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(app_->http_port())});
  int small = 4096;
  setsockopt(ws.next_layer().native_handle(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  ws.handshake("127.0.0.1", "/ws");
  ASSERT_TRUE(WaitFor([&] { return app_->hub().viewers.load() == 1; }, 5s));
  const double t0 = Status().sim_time();
  EXPECT_TRUE(WaitFor([&] { return app_->hub().viewers.load() == 0; }, 30s));
  EXPECT_GT(Status().sim_time(), t0 + 1.0);
}

v1::MapSnapshot Grid(uint64_t version, uint32_t w, uint32_t h, char fill) {
  v1::MapSnapshot m;
  m.set_version(version);
  m.mutable_grid()->set_width(w);
  m.mutable_grid()->set_height(h);
  m.mutable_grid()->set_resolution(0.05);
  m.mutable_grid()->set_data(std::string(static_cast<size_t>(w) * h, fill));
  return m;
}

TEST(MapTiles, ChangedTilesRebuildTheNewGridAndBigChangesAreFull) {
  v1::MapSnapshot a = Grid(1, 100, 70, static_cast<char>(-1));
  v1::MapSnapshot b = a;
  b.set_version(2);
  std::string& cells = *b.mutable_grid()->mutable_data();
  cells[0] = 0;             // tile (0, 0)
  cells[69 * 100 + 99] = 100;  // the clipped corner tile (96.., 64..)
  b.add_path()->set_x(1.5);
  auto update = dashboard::DiffMaps(a, b);
  ASSERT_TRUE(update);
  EXPECT_EQ(update->base_version(), 1u);
  ASSERT_EQ(update->tiles_size(), 2);
  EXPECT_EQ(update->tiles(1).x(), 96u);
  EXPECT_EQ(update->tiles(1).y(), 64u);
  EXPECT_EQ(update->tiles(1).width(), 4u);
  EXPECT_EQ(update->tiles(1).height(), 6u);
  EXPECT_TRUE(update->snapshot().grid().data().empty());
  EXPECT_EQ(update->snapshot().path_size(), 1);
  v1::OccupancyGrid rebuilt = a.grid();
  ASSERT_TRUE(dashboard::ApplyMapUpdate(*update, &rebuilt));
  EXPECT_EQ(rebuilt.data(), b.grid().data());

  // Nothing changed: no tiles. Everything changed, or the grid grew: a full frame.
  auto same = dashboard::DiffMaps(b, b);
  ASSERT_TRUE(same);
  EXPECT_EQ(same->tiles_size(), 0);
  EXPECT_FALSE(dashboard::DiffMaps(a, Grid(2, 100, 70, 0)));
  EXPECT_FALSE(dashboard::DiffMaps(a, Grid(2, 120, 70, static_cast<char>(-1))));
  EXPECT_NEAR(dashboard::FreeArea(b.grid()), 0.05 * 0.05, 1e-12);
  // A tile that does not fit is refused.
  v1::OccupancyGrid small = Grid(1, 10, 10, 0).grid();
  EXPECT_FALSE(dashboard::ApplyMapUpdate(*update, &small));
}

TEST(DashboardHistory, DecimatesAndForgetsOnReset) {
  dashboard::History h;
  v1::SceneModel scene;
  scene.set_reset_count(1);
  for (const char* n : {"world", "table_1", "base", "arm_link_1"}) scene.add_body_names(n);
  h.OnScene(scene);
  EXPECT_EQ(h.base_body(), 2);
  v1::RobotState st;
  for (int i = 0; i < 200; ++i) {  // 0.01 m per 0.05 s: a sample every 0.05 m
    st.set_sim_time(0.05 * i);
    st.mutable_estimated_pose()->set_x(0.01 * i);
    h.OnState(st);
  }
  const auto p = h.ToProto();
  EXPECT_EQ(p.reset_count(), 1u);
  EXPECT_EQ(p.trajectory_size() % 3, 0);
  EXPECT_GE(p.trajectory_size() / 3, 35);
  EXPECT_LE(p.trajectory_size() / 3, 45);
  EXPECT_EQ(p.tick_ms_size(), 400);
  for (int i = 0; i < 3 * static_cast<int>(dashboard::History::kMaxSamples); ++i) {
    st.set_sim_time(10.0 + i);
    h.OnState(st);
  }
  EXPECT_LE(h.ToProto().tick_ms_size(), 2 * static_cast<int>(dashboard::History::kMaxSamples));
  h.OnScene(scene);  // the same world again (a reconnect): kept
  EXPECT_GT(h.ToProto().trajectory_size(), 0);
  scene.set_reset_count(2);
  h.OnScene(scene);
  EXPECT_EQ(h.ToProto().trajectory_size(), 0);
}

// A turn that starts between two states 0.4 s apart (the gateway's spacing at high sim
// speed) is odometry's own motion, not a pose correction; a real jump still is one.
TEST(DashboardEvents, ATurnStartingBetweenStatesIsNoPoseCorrection) {
  dashboard::ActivityEvents events;
  v1::RobotState a;
  a.set_localization_mode(v1::GPS_ALWAYS);
  a.set_sim_time(1.0);
  EXPECT_TRUE(events.OnState(a).empty());
  // Still at the first state; turning at 1 rad/s from 0.05 s later: 0.35 rad by the second,
  // which measures 1 rad/s. The mid-point prediction says 0.2 rad, 0.15 rad short.
  v1::RobotState b = a;
  b.set_sim_time(1.4);
  b.mutable_estimated_pose()->set_yaw(0.35);
  b.mutable_measured_velocity()->set_yaw_rate(1.0);
  EXPECT_TRUE(events.OnState(b).empty());
  v1::RobotState c = b;
  c.set_sim_time(1.45);
  c.mutable_estimated_pose()->set_x(0.3);  // 0.3 m in 0.05 s while standing: a correction
  c.mutable_estimated_pose()->set_yaw(0.35 + 0.05);
  const auto jumped = events.OnState(c);
  ASSERT_EQ(jumped.size(), 1u);
  EXPECT_EQ(jumped[0].kind(), "pose_correction");
}

TEST_F(DashboardTest, MapStreamsAsFullGridThenTilesAndANewViewerGetsHistory) {
  WsClient a(app_->http_port());
  {
    v1::ExploreRequest req;
    v1::Mission m;
    auto ctx = Ctx();
    ASSERT_TRUE(mission_->Explore(ctx.get(), req, &m).ok());
  }
  // Viewer a: full grid first, then tile updates against the version it has.
  v1::OccupancyGrid grid;
  uint64_t version = 0;
  int fulls = 0, updates = 0;
  bool history = false;
  v1::DashboardFrame f;
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (std::chrono::steady_clock::now() < deadline && updates < 5) {
    ASSERT_TRUE(a.Read(&f));
    if (f.has_history()) history = true;
    if (f.has_map()) {
      ++fulls;
      grid = f.map().grid();
      version = f.map().version();
    } else if (f.has_map_update()) {
      ASSERT_GT(version, 0u) << "tiles before any full grid";
      ASSERT_EQ(f.map_update().base_version(), version) << "tiles against a version this viewer lacks";
      ASSERT_TRUE(dashboard::ApplyMapUpdate(f.map_update(), &grid));
      version = f.map_update().snapshot().version();
      ++updates;
    }
  }
  EXPECT_TRUE(history);
  EXPECT_GE(fulls, 1);
  ASSERT_GE(updates, 5) << "full " << fulls;
  // Viewer b joins: history (trajectory, coverage, the mission) and a full grid. Viewer a,
  // reading on, reaches b's version with the same cells.
  WsClient b(app_->http_port());
  v1::MapSnapshot b_map;
  bool b_history = false;
  const auto deadline_b = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline_b && !(b_map.version() && b_history)) {
    ASSERT_TRUE(b.Read(&f));
    EXPECT_FALSE(f.has_map_update() && !b_map.version()) << "tiles before the full grid";
    if (f.has_map()) b_map = f.map();
    if (f.has_history()) {
      b_history = true;
      EXPECT_GT(f.history().trajectory_size(), 0);
      EXPECT_GT(f.history().coverage_size(), 0);
      ASSERT_GE(f.history().missions_size(), 1);
      EXPECT_EQ(f.history().missions(0).kind(), v1::EXPLORE);
    }
  }
  ASSERT_TRUE(b_map.version() && b_history);
  const auto deadline_a = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline_a && version < b_map.version()) {
    ASSERT_TRUE(a.Read(&f));
    if (f.has_map()) {
      grid = f.map().grid();
      version = f.map().version();
    } else if (f.has_map_update() && f.map_update().base_version() == version) {
      ASSERT_TRUE(dashboard::ApplyMapUpdate(f.map_update(), &grid));
      version = f.map_update().snapshot().version();
    }
  }
  ASSERT_EQ(version, b_map.version()) << "viewer a skipped b's version";
  EXPECT_EQ(grid.data(), b_map.grid().data());
  v1::Mission m;
  auto ctx = Ctx();
  v1::CancelMissionRequest cancel;
  cancel.set_id(State().active_mission_id());
  if (!cancel.id().empty()) mission_->CancelMission(ctx.get(), cancel, &m);
}

}  // namespace
}  // namespace youbot::test
