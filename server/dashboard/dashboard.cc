#include "server/dashboard/dashboard.h"

#include <array>
#include <deque>
#include <filesystem>
#include <optional>
#include <thread>
#include <vector>

#include <pthread.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <google/protobuf/util/json_util.h>

#include "server/dashboard/commands.h"
#include "server/dashboard/history.h"
#include "server/dashboard/map_tiles.h"
#include "server/dashboard/static_files.h"

namespace youbot::server::dashboard {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using Frame = std::shared_ptr<const std::string>;
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

enum SlotKind { kScene, kHistory, kStatus, kMission, kState, kPoses, kNumSlots };
constexpr size_t kMaxQueuedEvents = 32;
constexpr size_t kMaxQueuedReplies = 16;
constexpr int kMaxPendingCommands = 8;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
constexpr auto kHttpTimeout = std::chrono::seconds(30);
constexpr auto kPollPeriod = std::chrono::milliseconds(5);  // how often the Hub is looked at
constexpr size_t kHistoryMissions = 20;
constexpr int kSendBuffer = 256 * 1024;  // bytes; a full map frame is about 100 KB
constexpr char kIoThreadName[] = "yb-dashboard";

// The map as a viewer may get it: the full snapshot, and the changed tiles against the
// version before (when the grid kept its shape). A viewer gets the tiles only when it
// has exactly that version; otherwise the full frame.
struct MapOffer {
  Frame full;
  Frame delta;
  uint64_t version = 0;
  uint64_t base = 0;
};

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

template <class F>
Frame MakeFrame(F&& fill) {
  v1::DashboardFrame frame;
  frame.set_publish_wall_time(WallNow());
  fill(frame);
  auto bytes = std::make_shared<std::string>();
  frame.SerializeToString(bytes.get());
  return bytes;
}

std::string ToJson(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions opt;
  opt.preserve_proto_field_names = true;
  opt.always_print_primitive_fields = true;
  if (!google::protobuf::util::MessageToJsonString(m, &out, opt).ok()) return "null";
  return out;
}

std::string_view PathOf(std::string_view target) {
  const size_t q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

}  // namespace

// What the gateway needs of a /ws viewer, whatever its transport (plain TCP or TLS).
class Viewer {
 public:
  virtual ~Viewer() = default;
  virtual void Offer(SlotKind kind, const Frame& frame) = 0;
  virtual void OfferMap(const MapOffer& map) = 0;
  virtual void ClearMap() = 0;
  virtual void OfferEvent(const Frame& frame) = 0;
  virtual void OfferReply(const Frame& frame) = 0;
  virtual bool Stalled(Clock::time_point now) const = 0;
  virtual bool closed() const = 0;
  virtual void Drop() = 0;
};

struct Dashboard::Impl {
  Impl(SimRunner& r, Hub& h, MissionRunner& m, DashboardOptions o)
      : runner(r), hub(h), missions(m), opt(std::move(o)),
        commands(r, m, TokenAuth(opt.token), opt.default_scenario_path) {}

  bool tls() const { return tls_context.has_value(); }
  bool LoadTls(std::string* error);
  void DoAccept();
  void Tick();
  void Offer(SlotKind kind, const Frame& frame);
  void OfferMap(const std::shared_ptr<const v1::MapSnapshot>& map);
  Frame HistoryFrame();
  void OfferEvents(const std::vector<v1::ServerEvent>& events);
  size_t ViewerCount();
  void AddViewer(const std::shared_ptr<Viewer>& s) { viewers.push_back(s); }
  void InitialFrames(Viewer& s);
  std::string StatusJson();

  SimRunner& runner;
  Hub& hub;
  MissionRunner& missions;
  const DashboardOptions opt;
  CommandHandler commands;

  std::optional<ssl::context> tls_context;  // set when the dashboard serves HTTPS/WSS
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer timer{ioc};
  std::thread io_thread;
  net::thread_pool workers{1};
  int port = 0;
  bool stopped = false;

  // io thread only
  std::vector<std::weak_ptr<Viewer>> viewers;
  std::array<Frame, kNumSlots> latest{};
  MapOffer latest_map;
  std::shared_ptr<const v1::MapSnapshot> prev_map;
  History history;
  ActivityEvents activity;
  double sim_time = 0;  // of the last state forwarded
  uint64_t scene_v = 0, status_v = 0, map_v = 0, state_v = 0, poses_v = 0, mission_v = 0;
  uint64_t event_seq = 0;
  Clock::time_point last_status{}, last_state{}, last_poses{};
};

// One /ws viewer over Stream (PlainStream or TlsStream, already handshaken). Lives on
// the io thread; owned by its pending async operations.
template <class Stream>
class WsSession : public Viewer, public std::enable_shared_from_this<WsSession<Stream>> {
 public:
  WsSession(Stream&& stream, Dashboard::Impl& impl)
      : ws_(std::move(stream)), impl_(impl), hub_(impl.hub) {}
  ~WsSession() {
    if (counted_) hub_.viewers.fetch_sub(1);
  }

  void Run(http::request<http::string_body> req) {
    req_ = std::move(req);
    // A bounded kernel send buffer: a viewer that stops reading stalls (and is dropped)
    // within seconds instead of after megabytes, and queued frames stay fresh.
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().set_option(net::socket_base::send_buffer_size(kSendBuffer), ec);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "youbot-server"); }));
    ws_.read_message_max(impl_.opt.max_ws_message);
    // One WebSocket frame per message: the shared bytes go out in one gather write
    // instead of one write per 4 KiB fragment (a map frame was 25 writes per viewer).
    ws_.auto_fragment(false);
    ws_.async_accept(req_, beast::bind_front_handler(&WsSession::OnAccept, this->shared_from_this()));
  }

  void Offer(SlotKind kind, const Frame& frame) override {
    if (closed_ || !frame) return;
    slots_[kind] = frame;
    Kick();
  }
  void OfferMap(const MapOffer& map) override {
    if (closed_ || !map.full) return;
    map_ = map;
    Kick();
  }
  // A new world has no map yet: drop a pending one of the old world.
  void ClearMap() override {
    map_ = {};
    sent_map_version_ = 0;
  }
  void OfferEvent(const Frame& frame) override {
    if (closed_) return;
    events_.push_back(frame);
    while (events_.size() > kMaxQueuedEvents) events_.pop_front();
    Kick();
  }
  void OfferReply(const Frame& frame) override {
    if (closed_) return;
    replies_.push_back(frame);
    while (replies_.size() > kMaxQueuedReplies) replies_.pop_front();
    Kick();
  }
  bool Stalled(Clock::time_point now) const override {
    return writing_ && now - write_started_ > impl_.opt.stall_timeout;
  }
  bool closed() const override { return closed_; }
  void Drop() override {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  void OnAccept(beast::error_code ec) {
    if (ec) return;  // Beast already answered a malformed upgrade with 400
    counted_ = true;
    hub_.viewers.fetch_add(1);
    impl_.AddViewer(this->shared_from_this());
    impl_.InitialFrames(*this);
    DoRead();
  }

  Frame Next() {
    if (!replies_.empty()) {
      Frame f = replies_.front();
      replies_.pop_front();
      return f;
    }
    for (int k : {kScene, kHistory, kStatus}) {
      if (slots_[k]) return std::exchange(slots_[k], nullptr);
    }
    if (map_.full) {
      MapOffer m = std::exchange(map_, MapOffer{});
      const bool tiles = m.delta && m.base == sent_map_version_;
      sent_map_version_ = m.version;
      return tiles ? m.delta : m.full;
    }
    if (slots_[kMission]) return std::exchange(slots_[kMission], nullptr);
    if (!events_.empty()) {
      Frame f = events_.front();
      events_.pop_front();
      return f;
    }
    for (int k : {kState, kPoses}) {
      if (slots_[k]) return std::exchange(slots_[k], nullptr);
    }
    return nullptr;
  }

  void Kick() {
    if (writing_ || closed_) return;
    in_flight_ = Next();
    if (!in_flight_) return;
    writing_ = true;
    write_started_ = Clock::now();
    ws_.binary(true);
    ws_.async_write(net::buffer(*in_flight_),
                    beast::bind_front_handler(&WsSession::OnWrite, this->shared_from_this()));
  }

  void OnWrite(beast::error_code ec, size_t) {
    writing_ = false;
    in_flight_.reset();
    if (ec) {
      closed_ = true;
      return;
    }
    Kick();
  }

  void DoRead() {
    ws_.async_read(rbuf_, beast::bind_front_handler(&WsSession::OnRead, this->shared_from_this()));
  }

  void OnRead(beast::error_code ec, size_t) {
    if (ec) {
      closed_ = true;  // closed, too big (Beast sends close 1009) or dropped
      return;
    }
    std::string text = beast::buffers_to_string(rbuf_.data());
    rbuf_.consume(rbuf_.size());
    if (!ws_.got_text()) {
      Reply("", grpc::StatusCode::INVALID_ARGUMENT,
            "binary frames are not accepted; send JSON text commands");
    } else if (pending_commands_ >= kMaxPendingCommands) {
      Reply("", grpc::StatusCode::RESOURCE_EXHAUSTED,
            "too many commands in flight; wait for their replies");
    } else {
      ++pending_commands_;
      std::weak_ptr<WsSession> weak = this->shared_from_this();
      Dashboard::Impl* impl = &impl_;
      net::post(impl_.workers, [impl, weak, text = std::move(text)] {
        v1::CommandReply reply = impl->commands.Execute(text);
        Frame frame = MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_reply() = reply; });
        net::post(impl->ioc, [weak, frame] {
          if (auto self = weak.lock()) {
            --self->pending_commands_;
            self->OfferReply(frame);
          }
        });
      });
    }
    DoRead();
  }

  void Reply(const std::string& command, grpc::StatusCode code, const std::string& message) {
    OfferReply(MakeFrame([&](v1::DashboardFrame& f) {
      auto* r = f.mutable_reply();
      r->set_command(command);
      r->set_ok(code == grpc::StatusCode::OK);
      r->set_code(CodeName(code));
      r->set_message(message);
    }));
  }

  websocket::stream<Stream> ws_;
  Dashboard::Impl& impl_;
  Hub& hub_;
  http::request<http::string_body> req_;
  beast::flat_buffer rbuf_;
  std::array<Frame, kNumSlots> slots_{};
  MapOffer map_;
  uint64_t sent_map_version_ = 0;  // the grid this viewer has
  std::deque<Frame> events_, replies_;
  Frame in_flight_;
  bool writing_ = false;
  bool closed_ = false;
  bool counted_ = false;
  int pending_commands_ = 0;
  Clock::time_point write_started_{};
};

// One HTTP connection over Stream: static files, /api/status, or the upgrade to a
// WsSession. Over TLS the handshake comes first (bounded by the HTTP timeout).
template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(tcp::socket&& socket, Dashboard::Impl& impl)
    requires std::is_same_v<Stream, PlainStream>
      : stream_(std::move(socket)), impl_(impl) {}
  HttpSession(tcp::socket&& socket, ssl::context& context, Dashboard::Impl& impl)
    requires std::is_same_v<Stream, TlsStream>
      : stream_(std::move(socket), context), impl_(impl) {}

  void Run() {
    if constexpr (std::is_same_v<Stream, TlsStream>) {
      beast::get_lowest_layer(stream_).expires_after(kHttpTimeout);
      stream_.async_handshake(ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code ec) {
                                if (!ec) self->DoRead();  // a failed handshake just drops
                              });
    } else {
      DoRead();
    }
  }

 private:
  void DoRead() {
    parser_.emplace();
    parser_->header_limit(static_cast<uint32_t>(impl_.opt.max_header));
    parser_->body_limit(impl_.opt.max_body);
    beast::get_lowest_layer(stream_).expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnRead, this->shared_from_this()));
  }

  void OnRead(beast::error_code ec, size_t) {
    if (ec == http::error::end_of_stream) return Close();
    if (ec == http::error::header_limit)
      return SendText(http::status::request_header_fields_too_large, "request header too large\n",
                      false);
    if (ec == http::error::body_limit)
      return SendText(http::status::payload_too_large, "request body too large\n", false);
    if (ec) {
      if (ec.category() == http::make_error_code(http::error::bad_method).category())
        return SendText(http::status::bad_request, "malformed HTTP request\n", false);
      return;  // timeout or reset: just drop
    }
    http::request<http::string_body> req = parser_->release();
    const std::string_view path = PathOf(std::string_view(req.target().data(), req.target().size()));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return SendText(http::status::not_found, "no WebSocket here; use /ws\n", false);
      if (impl_.ViewerCount() >= impl_.opt.max_viewers)
        return SendText(http::status::service_unavailable, "too many viewers; retry later\n", false);
      beast::get_lowest_layer(stream_).expires_never();
      std::make_shared<WsSession<Stream>>(std::move(stream_), impl_)->Run(std::move(req));
      return;
    }
    Handle(std::move(req), path);
  }

  void Handle(http::request<http::string_body>&& req, std::string_view path) {
    keep_alive_ = req.keep_alive();
    const bool head = req.method() == http::verb::head;
    if (req.method() != http::verb::get && !head) {
      http::response<http::string_body> res{http::status::method_not_allowed, req.version()};
      res.set(http::field::allow, "GET, HEAD");
      res.set(http::field::content_type, "text/plain; charset=utf-8");
      res.body() = "only GET and HEAD are served\n";
      return Send(std::move(res));
    }
    if (path == "/ws")
      return SendText(http::status::upgrade_required, "/ws needs a WebSocket upgrade\n", keep_alive_);
    if (path == "/api/status") {
      http::response<http::string_body> res{http::status::ok, req.version()};
      res.set(http::field::content_type, "application/json");
      res.set(http::field::cache_control, "no-cache");
      res.body() = impl_.StatusJson();
      if (head) res.body().clear();
      return Send(std::move(res));
    }
    auto file = ResolveTarget(path, impl_.opt.web_root, impl_.opt.proto_root);
    std::error_code fec;
    if (!file || !std::filesystem::is_regular_file(*file, fec))
      return SendText(http::status::not_found, "not found\n", keep_alive_);
    beast::error_code ec;
    http::file_body::value_type body;
    body.open(file->c_str(), beast::file_mode::scan, ec);
    if (ec) return SendText(http::status::not_found, "not found\n", keep_alive_);
    const auto size = body.size();
    const std::string type(MimeType(file->string()));
    if (head) {
      http::response<http::empty_body> res{http::status::ok, req.version()};
      res.set(http::field::content_type, type);
      res.content_length(size);
      return Send(std::move(res));
    }
    http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                        std::make_tuple(http::status::ok, req.version())};
    res.set(http::field::content_type, type);
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.content_length(size);
    Send(std::move(res));
  }

  void SendText(http::status status, const std::string& text, bool keep_alive) {
    keep_alive_ = keep_alive;
    http::response<http::string_body> res{status, 11};
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.body() = text;
    Send(std::move(res));
  }

  template <class Body>
  void Send(http::response<Body>&& res) {
    res.set(http::field::server, "youbot-server");
    res.keep_alive(keep_alive_);
    res.prepare_payload();
    auto sp = std::make_shared<http::response<Body>>(std::move(res));
    http::async_write(stream_, *sp,
                      [self = this->shared_from_this(), sp](beast::error_code ec, size_t) {
                        if (ec || sp->need_eof()) return self->Close();
                        self->DoRead();
                      });
  }

  void Close() {
    if constexpr (std::is_same_v<Stream, TlsStream>) {
      beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(5));
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
    } else {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    }
  }

  Stream stream_;
  Dashboard::Impl& impl_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool keep_alive_ = false;
};

void Dashboard::Impl::DoAccept() {
  acceptor.async_accept(ioc, [this](beast::error_code ec, tcp::socket socket) {
    if (stopped) return;
    if (!ec) {
      if (tls_context)
        std::make_shared<HttpSession<TlsStream>>(std::move(socket), *tls_context, *this)->Run();
      else
        std::make_shared<HttpSession<PlainStream>>(std::move(socket), *this)->Run();
    }
    DoAccept();
  });
}

bool Dashboard::Impl::LoadTls(std::string* error) {
  if (opt.tls_cert_pem.empty() && opt.tls_key_pem.empty()) return true;
  if (opt.tls_cert_pem.empty() || opt.tls_key_pem.empty()) {
    *error = "the dashboard's TLS needs both a certificate and a key (--tls-cert, --tls-key)";
    return false;
  }
  tls_context.emplace(ssl::context::tls_server);
  beast::error_code ec;
  tls_context->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                               ssl::context::no_sslv3 | ssl::context::no_tlsv1 |
                               ssl::context::no_tlsv1_1 | ssl::context::single_dh_use,
                           ec);
  if (!ec) tls_context->use_certificate_chain(net::buffer(opt.tls_cert_pem), ec);
  if (ec) {
    *error = "dashboard TLS: --tls-cert is not a usable certificate chain: " + ec.message();
    return false;
  }
  tls_context->use_private_key(net::buffer(opt.tls_key_pem), ssl::context::pem, ec);
  if (ec) {
    *error = "dashboard TLS: --tls-key is not a usable private key: " + ec.message();
    return false;
  }
  if (SSL_CTX_check_private_key(tls_context->native_handle()) != 1) {
    *error = "dashboard TLS: the --tls-key does not match the --tls-cert";
    return false;
  }
  return true;
}

size_t Dashboard::Impl::ViewerCount() {
  size_t n = 0;
  for (const auto& w : viewers)
    if (auto s = w.lock(); s && !s->closed()) ++n;
  return n;
}

void Dashboard::Impl::Offer(SlotKind kind, const Frame& frame) {
  latest[kind] = frame;
  if (!frame) return;
  for (const auto& w : viewers)
    if (auto s = w.lock()) s->Offer(kind, frame);
}

void Dashboard::Impl::OfferMap(const std::shared_ptr<const v1::MapSnapshot>& map) {
  if (!map) {
    latest_map = {};
    prev_map = nullptr;
    for (const auto& w : viewers)
      if (auto s = w.lock()) s->ClearMap();
    return;
  }
  MapOffer offer;
  offer.version = map->version();
  offer.full = MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_map() = *map; });
  if (prev_map) {
    if (auto update = DiffMaps(*prev_map, *map)) {
      offer.base = prev_map->version();
      offer.delta = MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_map_update() = std::move(*update); });
    }
  }
  prev_map = map;
  latest_map = offer;
  for (const auto& w : viewers)
    if (auto s = w.lock()) s->OfferMap(offer);
}

Frame Dashboard::Impl::HistoryFrame() {
  return MakeFrame([&](v1::DashboardFrame& f) {
    v1::DashboardHistory* h = f.mutable_history();
    *h = history.ToProto();
    for (v1::Mission& m : missions.List(kHistoryMissions)) *h->add_missions() = std::move(m);
  });
}

// Each event is encoded once; every viewer queues the same bytes.
void Dashboard::Impl::OfferEvents(const std::vector<v1::ServerEvent>& events) {
  for (const auto& ev : events) {
    Frame frame = MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_event() = ev; });
    for (const auto& w : viewers)
      if (auto s = w.lock()) s->OfferEvent(frame);
  }
}

void Dashboard::Impl::InitialFrames(Viewer& s) {
  for (int k = 0; k < kNumSlots; ++k) s.Offer(static_cast<SlotKind>(k), latest[k]);
  s.Offer(kHistory, HistoryFrame());
  s.OfferMap(latest_map);  // the full grid: a new viewer has no version yet
}

std::string Dashboard::Impl::StatusJson() {
  std::string out = "{\"status\":";
  auto status = hub.status.Get();
  if (status) {
    v1::SimulationStatus st = *status;
    st.set_viewers(hub.viewers.load());
    out += ToJson(st);
  } else {
    out += "null";
  }
  out += ",\"state\":";
  if (auto state = hub.state.Get()) {
    v1::RobotState st = *state;
    st.clear_scan();
    out += ToJson(st);
  } else {
    out += "null";
  }
  out += ",\"mission\":";
  if (auto m = missions.Latest()) out += ToJson(*m);
  else out += "null";
  out += ",\"auth\":{\"token_required\":";
  out += opt.token.empty() ? "false" : "true";
  out += "}}\n";
  return out;
}

void Dashboard::Impl::Tick() {
  if (stopped) return;
  const auto now = Clock::now();
  viewers.erase(std::remove_if(viewers.begin(), viewers.end(),
                               [&](const std::weak_ptr<Viewer>& w) {
                                 auto s = w.lock();
                                 if (!s || s->closed()) return true;
                                 if (s->Stalled(now)) {
                                   s->Drop();  // never wait for a stalled viewer
                                   return true;
                                 }
                                 return false;
                               }),
                viewers.end());

  if (auto [scene, v] = hub.scene.GetWithVersion(); v != scene_v) {
    scene_v = v;
    if (scene) {
      history.OnScene(*scene);
      activity.OnScene(*scene);
      Offer(kScene, MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_scene() = *scene; }));
    }
  }
  if (auto [map, v] = hub.map.GetWithVersion(); v != map_v) {
    map_v = v;
    if (map) history.OnMap(*map, FreeArea(map->grid()));
    OfferMap(map);
    if (map) OfferEvents(activity.OnMap(*map));
  }
  // Poses and state go out as soon as the sim publishes them, at most once per
  // frame_period and state_period (at speed 0 the sim publishes states far faster than a
  // page draws).
  if (now - last_state >= opt.state_period) {
    if (auto [state, v] = hub.state.GetWithVersion(); v != state_v) {
      state_v = v;
      last_state = now;
      if (state) {
        history.OnState(*state);
        sim_time = state->sim_time();
        Offer(kState, MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_state() = *state; }));
        OfferEvents(activity.OnState(*state));
      }
    }
  }
  if (now - last_poses >= opt.frame_period) {
    if (auto [poses, v] = hub.poses.GetWithVersion(); v != poses_v) {
      poses_v = v;
      last_poses = now;
      if (poses) {
        history.OnPoses(*poses);
        Offer(kPoses, MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_poses() = *poses; }));
      }
    }
  }
  if (auto [status, v] = hub.status.GetWithVersion();
      v != status_v && (now - last_status >= kStatusPeriod || status_v == 0)) {
    status_v = v;
    last_status = now;
    if (status)
      Offer(kStatus, MakeFrame([&](v1::DashboardFrame& f) {
              *f.mutable_status() = *status;
              f.mutable_status()->set_viewers(hub.viewers.load());
            }));
  }
  if (const uint64_t v = missions.version(); v != mission_v) {
    mission_v = v;
    if (auto m = missions.Latest()) {
      Offer(kMission, MakeFrame([&](v1::DashboardFrame& f) { *f.mutable_mission() = *m; }));
      OfferEvents(activity.OnMission(*m, sim_time));
    }
  }
  OfferEvents(hub.EventsSince(event_seq, &event_seq));
  timer.expires_after(std::min<Clock::duration>(kPollPeriod, opt.frame_period));
  timer.async_wait([this](beast::error_code ec) {
    if (!ec) Tick();
  });
}

Dashboard::Dashboard(SimRunner& runner, Hub& hub, MissionRunner& missions, DashboardOptions options)
    : impl_(std::make_unique<Impl>(runner, hub, missions, std::move(options))) {}

Dashboard::~Dashboard() { Stop(); }

int Dashboard::port() const { return impl_->port; }
bool Dashboard::tls() const { return impl_->tls(); }

bool Dashboard::Start(std::string* error) {
  Impl& d = *impl_;
  if (!d.LoadTls(error)) return false;
  beast::error_code ec;
  const auto address = net::ip::make_address(d.opt.bind, ec);
  if (ec) {
    *error = "--bind '" + d.opt.bind + "' is not an IP address";
    return false;
  }
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(d.opt.port));
  d.acceptor.open(endpoint.protocol(), ec);
  if (!ec) d.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) d.acceptor.bind(endpoint, ec);
  if (!ec) d.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    *error = "cannot listen for HTTP on " + d.opt.bind + ":" + std::to_string(d.opt.port) + ": " +
             ec.message();
    return false;
  }
  d.port = d.acceptor.local_endpoint().port();
  d.DoAccept();
  d.Tick();
  d.io_thread = std::thread([&d] {
    pthread_setname_np(pthread_self(), kIoThreadName);  // benchmarks find its CPU time by name
    d.ioc.run();
  });
  return true;
}

void Dashboard::Stop() {
  Impl& d = *impl_;
  if (!d.io_thread.joinable()) return;
  net::post(d.ioc, [&d] {
    d.stopped = true;
    beast::error_code ec;
    d.acceptor.close(ec);
    d.timer.cancel();
    for (const auto& w : d.viewers)
      if (auto s = w.lock()) s->Drop();
    d.viewers.clear();
    d.ioc.stop();
  });
  d.io_thread.join();
  d.workers.join();
}

}  // namespace youbot::server::dashboard
