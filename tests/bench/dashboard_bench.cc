// Dashboard: what WebSocket viewers cost the sim and what one viewer gets. The whole
// server runs in-process at speed 0 (as fast as possible) exploring the default house;
// phases with 0, 1, 10 and 50 viewers connected are interleaved over several rounds, in
// a rotated order each round, so load drifting on a shared machine hits every count
// alike. Each count's real-time factor is reported as the median of its ratio to the
// 0-viewer phase of the same round. Viewer 0 parses every frame (rate, latency, what
// full grids would have cost); the others only count bytes.
//
// CPU: the gateway's io thread (named "yb-dashboard" by the server) and the test viewers'
// thread are read from /proc/self/task/*/stat per phase; what the rest of the process used
// (the sim thread and the autonomy, the gRPC threads idle) is divided by the sim time it
// advanced: CPU per sim second, which load from other processes does not change the way it
// changes the real-time factor.
//
// Latency is publish_wall_time (stamped when the gateway takes a snapshot from the Hub,
// within one 5 ms poll of the sim publishing it) to the moment the viewer has read the
// frame, both on this host's clock.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <dirent.h>
#include <fstream>
#include <memory>
#include <pthread.h>
#include <sstream>
#include <unistd.h>
#include <mutex>
#include <string>
#include <thread>
#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "server/app/server_app.h"
#include "server/missions/explore_mission.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"
#include "youbot/v1/dashboard.pb.h"

namespace youbot::bench {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// CPU seconds (user + system) of this process's threads named `name`.
double ThreadCpuSeconds(const std::string& name) {
  double total = 0;
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  DIR* dir = opendir("/proc/self/task");
  if (!dir) return 0;
  while (dirent* e = readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    const std::string base = std::string("/proc/self/task/") + e->d_name;
    std::ifstream comm(base + "/comm");
    std::string c;
    if (!std::getline(comm, c) || c != name) continue;
    std::ifstream stat(base + "/stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const size_t close = line.rfind(')');  // the comm may hold spaces
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {  // fields 14, 15: utime, stime
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    total += (utime + stime) / tick;
  }
  closedir(dir);
  return total;
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

constexpr char kGatewayThread[] = "yb-dashboard";
constexpr char kViewerThread[] = "bench-viewers";

struct Counters {
  std::atomic<uint64_t> bytes{0};
  std::atomic<uint64_t> frames{0};
  std::atomic<uint64_t> poses{0};
  std::atomic<uint64_t> full_grid_bytes{0};  // bytes had every map frame been a full grid
  std::mutex mu;
  std::vector<double> latency;  // s
};

class Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  Viewer(net::io_context& ioc, bool parse) : ws_(ioc), parse_(parse) {}

  bool Connect(int port) {
    beast::error_code ec;
    ws_.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)}, ec);
    if (!ec) ws_.handshake("127.0.0.1", "/ws", ec);
    return !ec;
  }
  void Start() { Read(); }
  void Close() {
    closed_ = true;
    beast::error_code ec;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ec);
    ws_.next_layer().close(ec);
  }
  Counters& counters() { return c_; }

 private:
  void Read() {
    ws_.async_read(buf_, [self = shared_from_this()](beast::error_code ec, size_t n) {
      if (ec || self->closed_) return;
      self->OnFrame(n);
      self->buf_.consume(self->buf_.size());
      self->Read();
    });
  }
  void OnFrame(size_t n) {
    c_.bytes += n;
    c_.frames += 1;
    if (!parse_) return;
    const double now = WallNow();
    v1::DashboardFrame f;
    if (!f.ParseFromString(beast::buffers_to_string(buf_.data()))) return;
    if (f.has_poses()) c_.poses += 1;
    if (f.has_poses() || f.has_state()) {
      std::lock_guard lock(c_.mu);
      c_.latency.push_back(now - f.publish_wall_time());
    }
    if (f.has_map_update()) {
      const auto& g = f.map_update().snapshot().grid();
      c_.full_grid_bytes += n + static_cast<uint64_t>(g.width()) * g.height();
    } else {
      c_.full_grid_bytes += n;
    }
  }

  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buf_;
  bool parse_;
  bool closed_ = false;
  Counters c_;
};

struct Phase {
  double rtf = 0;
  double fps = 0, pose_fps = 0, bytes_per_viewer = 0, full_grid_bytes = 0;
  double p50 = 0, p99 = 0;
  double gateway_cpu = 0;  // share of one core
  double viewer_cpu = 0;   // the test viewers' thread, share of one core
  double sim_cpu_per_sim_s = 0;  // the rest of the process, CPU s per sim s
};

double Median(std::vector<double> v) { return Quantile(std::move(v), 0.5); }

}  // namespace

bool RunDashboard(const BenchOptions& options) {
  server::ServerConfig config;
  config.scenario_path = options.default_house;
  config.default_scenario_path = options.default_house;
  config.web_root = options.source_dir + "/web";
  config.proto_root = options.source_dir + "/proto";
  config.speed = 0.0;
  config.grpc_port = 0;
  config.http_port = 0;
  server::ServerApp app(config);
  std::string error;
  if (!app.Start(&error)) {
    std::fprintf(stderr, "dashboard bench: %s\n", error.c_str());
    return false;
  }
  auto sim_time = [&] {
    auto st = app.hub().status.Get();
    return st ? st->sim_time() : 0.0;
  };
  // Keeps an exploration running: a finished one is followed by a Reset and a new one.
  auto ensure_exploring = [&]() -> bool {
    if (app.missions().has_active()) return true;
    if (sim_time() > 1.0) {
      server::ResetSpec spec;
      spec.cancel_mission = true;
      if (!app.runner().Reset(std::move(spec), nullptr).ok()) return false;
    }
    v1::Mission m;
    return app.runner()
        .StartMission(v1::EXPLORE, "", [] { return std::make_unique<server::ExploreTask>(0.0); }, &m)
        .ok();
  };

  net::io_context ioc;
  auto guard = net::make_work_guard(ioc);
  std::thread io([&] {
    pthread_setname_np(pthread_self(), kViewerThread);
    ioc.run();
  });

  const std::vector<int> counts = {0, 1, 10, 50};
  const int rounds = options.quick ? 1 : 5;
  const double phase_s = options.quick ? 2.0 : 3.0;
  std::vector<std::vector<Phase>> results(counts.size());
  bool ok = true;
  for (int round = 0; round < rounds && ok; ++round) {
    for (size_t k = 0; k < counts.size() && ok; ++k) {
      const size_t ci = (k + static_cast<size_t>(round)) % counts.size();
      const int n = counts[ci];
      if (!ensure_exploring()) {
        std::fprintf(stderr, "dashboard bench: cannot start the exploration\n");
        ok = false;
        break;
      }
      std::vector<std::shared_ptr<Viewer>> viewers;
      for (int i = 0; i < n; ++i) {
        auto v = std::make_shared<Viewer>(ioc, i == 0);
        if (!v->Connect(app.http_port())) {
          std::fprintf(stderr, "dashboard bench: viewer %d cannot connect\n", i);
          ok = false;
          break;
        }
        net::post(ioc, [v] { v->Start(); });
        viewers.push_back(std::move(v));
      }
      // Let the initial frames (scene, full map) pass, then measure.
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      std::vector<uint64_t> b0, f0, p0, gb0;
      for (auto& v : viewers) {
        b0.push_back(v->counters().bytes);
        f0.push_back(v->counters().frames);
        p0.push_back(v->counters().poses);
        gb0.push_back(v->counters().full_grid_bytes);
        std::lock_guard lock(v->counters().mu);
        v->counters().latency.clear();
      }
      const double s0 = sim_time();
      const double g0 = ThreadCpuSeconds(kGatewayThread), v0 = ThreadCpuSeconds(kViewerThread);
      const double c0 = ProcessCpuSeconds();
      const auto w0 = Clock::now();
      std::this_thread::sleep_for(std::chrono::duration<double>(phase_s));
      const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
      Phase ph;
      const double sim_s = sim_time() - s0;
      ph.rtf = sim_s / wall;
      const double g = ThreadCpuSeconds(kGatewayThread) - g0, v = ThreadCpuSeconds(kViewerThread) - v0;
      ph.gateway_cpu = g / wall;
      ph.viewer_cpu = v / wall;
      if (sim_s > 0) ph.sim_cpu_per_sim_s = (ProcessCpuSeconds() - c0 - g - v) / sim_s;
      if (n > 0) {
        Counters& cv = viewers[0]->counters();
        ph.fps = (cv.frames - f0[0]) / wall;
        ph.pose_fps = (cv.poses - p0[0]) / wall;
        ph.full_grid_bytes = (cv.full_grid_bytes - gb0[0]) / wall;
        double bytes = 0;
        for (size_t i = 0; i < viewers.size(); ++i) bytes += viewers[i]->counters().bytes - b0[i];
        ph.bytes_per_viewer = bytes / wall / n;
        std::lock_guard lock(cv.mu);
        ph.p50 = Quantile(cv.latency, 0.5);
        ph.p99 = Quantile(cv.latency, 0.99);
      }
      results[ci].push_back(ph);
      for (auto& v : viewers) net::post(ioc, [v] { v->Close(); });
      const auto deadline = Clock::now() + std::chrono::seconds(10);
      while (app.hub().viewers.load() > 0 && Clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  guard.reset();
  ioc.stop();
  io.join();
  app.Stop();
  if (!ok) return false;

  auto med = [&](size_t ci, double Phase::*field) {
    std::vector<double> v;
    for (const Phase& p : results[ci]) v.push_back(p.*field);
    return Median(v);
  };
  const double rtf0 = med(0, &Phase::rtf);
  // Ratio to the 0-viewer phase of the same round, median over rounds.
  auto ratio = [&](size_t ci) {
    std::vector<double> v;
    for (size_t r = 0; r < results[ci].size() && r < results[0].size(); ++r)
      if (results[0][r].rtf > 0) v.push_back(results[ci][r].rtf / results[0][r].rtf);
    return Median(v);
  };
  BenchTable table("Dashboard (default house exploring at speed 0, " + std::to_string(rounds) +
                   " interleaved rounds of " + std::to_string(static_cast<int>(phase_s)) + " s, medians)");
  table.Add("real-time factor, 0 viewers", rtf0, "x");
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("real-time factor, " + std::to_string(counts[ci]) + " viewers", med(ci, &Phase::rtf), "x",
              "0 viewers", rtf0);
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("real-time factor ratio, " + std::to_string(counts[ci]) + " viewers / 0, same round",
              ratio(ci), "");
  const double sim_cpu0 = med(0, &Phase::sim_cpu_per_sim_s);
  table.Add("sim + autonomy CPU per sim second, 0 viewers", sim_cpu0, "s/s");
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("sim + autonomy CPU per sim second, " + std::to_string(counts[ci]) + " viewers",
              med(ci, &Phase::sim_cpu_per_sim_s), "s/s", "0 viewers", sim_cpu0);
  for (size_t ci = 0; ci < counts.size(); ++ci) {
    const std::string of = ", " + std::to_string(counts[ci]) + " viewers";
    table.Add("gateway io thread CPU" + of, 100 * med(ci, &Phase::gateway_cpu), "% core");
    table.Add("test viewers' thread CPU" + of, 100 * med(ci, &Phase::viewer_cpu), "% core");
  }
  for (size_t ci = 1; ci < counts.size(); ++ci) {
    const std::string of = " (" + std::to_string(counts[ci]) + " connected)";
    table.Add("frames/s to one viewer" + of, med(ci, &Phase::fps), "1/s");
    table.Add("pose frames/s to one viewer" + of, med(ci, &Phase::pose_fps), "1/s");
    table.Add("latency p50, publish to receive" + of, 1000 * med(ci, &Phase::p50), "ms");
    table.Add("latency p99, publish to receive" + of, 1000 * med(ci, &Phase::p99), "ms");
    table.Add("bytes/s per viewer" + of, med(ci, &Phase::bytes_per_viewer) / 1024, "KiB/s",
              "viewer 0 had every map been a full grid", med(ci, &Phase::full_grid_bytes) / 1024);
  }
  table.Print();
  const double drop50 = 1.0 - ratio(3);
  std::printf("real-time factor drop with 50 viewers: %.1f %% (bar: < 5 %%)\n", 100 * drop50);
  std::printf("per-round ratios 50 viewers / 0:");
  for (size_t r = 0; r < results[3].size() && r < results[0].size(); ++r)
    if (results[0][r].rtf > 0) std::printf(" %.3f", results[3][r].rtf / results[0][r].rtf);
  std::printf("\n");
  return rtf0 > 0;
}

}  // namespace youbot::bench
