// youbot_bench_viewers: N dashboard WebSocket viewers in a process of their own, for the
// dashboard bench (dashboard_bench.cc), so that the viewers' CPU is not the server's.
//
// Usage: youbot_bench_viewers --port P --count N [--nice 19] [--group-nice 0]
//
// It lowers its own priority (nice 19 by default: the viewers stand for browsers on other
// machines, which take no CPU from the sim) and starts a session of its own (so, with
// autogroup scheduling, an autogroup of its own at --group-nice, and the kernel does not
// take its CPU out of the server's group share), connects N viewers to ws://127.0.0.1:P/ws
// (viewer 0 parses every frame: pose rate, latency, what full grids would have cost; the
// others only count bytes) and prints "ready <connected>". Then it answers lines on
// stdin:
//   measure   starts a measurement window (counters and CPU time are read)
//   report    prints "report <key>=<value> ..." for the window and exits
// EOF on stdin ends it too. Latency is the frame's publish_wall_time (stamped by the
// gateway) to the moment viewer 0 has read it, both on this host's clock.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "tests/bench/bench_table.h"
#include "youbot/v1/dashboard.pb.h"

namespace {

using youbot::bench::Quantile;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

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
  Viewer(net::io_context& ioc, bool parse, Counters& counters) : ws_(ioc), parse_(parse), c_(counters) {}

  bool Connect(int port) {
    beast::error_code ec;
    ws_.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)}, ec);
    if (!ec) ws_.handshake("127.0.0.1", "/ws", ec);
    return !ec;
  }
  void Start() { Read(); }
  bool alive() const { return alive_; }

 private:
  void Read() {
    ws_.async_read(buf_, [self = shared_from_this()](beast::error_code ec, size_t n) {
      if (ec) {
        self->alive_ = false;
        return;
      }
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
    youbot::v1::DashboardFrame f;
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
  Counters& c_;
  std::atomic<bool> alive_{true};
};

int Usage() {
  std::fprintf(stderr, "usage: youbot_bench_viewers --port P --count N [--nice 19] [--group-nice 0]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int port = 0, count = 0, niceness = 19, group_nice = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (a == "--port") port = v;
    else if (a == "--count") count = v;
    else if (a == "--nice") niceness = v;
    else if (a == "--group-nice") group_nice = v;
    else return Usage();
  }
  if (port <= 0 || count <= 0) return Usage();
  // A session of its own, so that with autogroup scheduling its CPU does not come out of
  // the server's group share (its group competes like any other job's; at group nice 19
  // on a loaded host it got too little CPU to read 50 streams: 0.7 frames/s).
  setsid();
  if (std::FILE* group = std::fopen("/proc/self/autogroup", "w")) {
    std::fprintf(group, "%d", group_nice);
    std::fclose(group);
  }
  if (setpriority(PRIO_PROCESS, 0, niceness) != 0) std::perror("setpriority");

  net::io_context ioc;
  Counters first, rest;  // viewer 0's, and the others' (bytes only)
  std::vector<std::shared_ptr<Viewer>> viewers;
  for (int i = 0; i < count; ++i) {
    auto v = std::make_shared<Viewer>(ioc, i == 0, i == 0 ? first : rest);
    if (!v->Connect(port)) {
      std::fprintf(stderr, "viewer %d cannot connect to port %d\n", i, port);
      break;
    }
    v->Start();
    viewers.push_back(std::move(v));
  }
  std::thread io([&] { ioc.run(); });
  std::printf("ready %zu\n", viewers.size());
  std::fflush(stdout);

  uint64_t b0 = 0, f0 = 0, p0 = 0, g0 = 0;
  double cpu0 = 0, wall0 = 0;
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line == "measure") {
      b0 = first.bytes + rest.bytes;
      f0 = first.frames;
      p0 = first.poses;
      g0 = first.full_grid_bytes;
      {
        std::lock_guard lock(first.mu);
        first.latency.clear();
      }
      cpu0 = ProcessCpuSeconds();
      wall0 = WallNow();
    } else if (line == "report") {
      const double wall = std::max(1e-6, WallNow() - wall0);
      const double cpu = ProcessCpuSeconds() - cpu0;
      std::vector<double> latency;
      {
        std::lock_guard lock(first.mu);
        latency = first.latency;
      }
      size_t alive = 0;
      for (const auto& v : viewers) alive += v->alive();
      const double n = static_cast<double>(std::max<size_t>(1, viewers.size()));
      std::printf(
          "report fps=%.3f pose_fps=%.3f bytes_per_viewer=%.1f full_grid_bytes=%.1f p50=%.6f p99=%.6f "
          "cpu=%.6f wall=%.6f alive=%zu\n",
          (first.frames - f0) / wall, (first.poses - p0) / wall,
          static_cast<double>(first.bytes + rest.bytes - b0) / wall / n, (first.full_grid_bytes - g0) / wall,
          Quantile(latency, 0.5), Quantile(latency, 0.99), cpu, wall, alive);
      std::fflush(stdout);
      break;
    }
  }
  ioc.stop();
  io.join();
  return 0;
}
