// Dashboard: what WebSocket viewers cost the server and what one viewer gets. The whole
// server runs in-process at speed 0 (as fast as possible) on the default house; phases
// with 0, 1, 10 and 50 viewers connected are interleaved over several rounds, in a
// rotated order each round, so load drifting on a shared machine hits every count alike.
// Every phase measures the same work: a Reset, the viewers connect, a new exploration
// starts, and the wall time of the same window of its sim time is taken (the sim is
// deterministic at speed 0). Each count's real-time factor is reported as the median of
// its ratio to the 0-viewer phase of the same round.
//
// The viewers run in a process of their own (youbot_bench_viewers, dashboard_viewers.cc)
// at nice 19, in a session (autogroup) of their own: they stand for browsers on other
// machines, so their CPU must not be counted as the server's nor come out of the server
// process's scheduling share. Viewer 0 parses every frame
// (rate, latency, what full grids would have cost); the others only count bytes.
//
// CPU, per phase: the server process's CPU time (sim thread, autonomy, gateway, gRPC; the
// bench's own main thread only sleeps) divided by the sim time it advanced: CPU per sim
// second, which load from other processes does not change the way it changes the
// real-time factor. Beside it the gateway io thread (named "yb-dashboard" by the server,
// read from /proc/self/task/*/stat) and the viewer process's CPU, as shares of one core.
//
// Latency is publish_wall_time (stamped when the gateway takes a snapshot from the Hub,
// within one 5 ms poll of the sim publishing it) to the moment the viewer has read the
// frame, both on this host's clock.
#include <dirent.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/app/server_app.h"
#include "server/missions/explore_mission.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;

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

// The viewer process: started with N viewers, driven by "measure" / "report" lines on
// its stdin, answering on its stdout (see dashboard_viewers.cc). RAII: the destructor
// closes its stdin and reaps it (killing it when it does not end within 10 s).
class ViewerProcess {
 public:
  ViewerProcess(int port, int count) {
    int in[2], out[2];
    if (pipe(in) != 0) return;
    if (pipe(out) != 0) {
      close(in[0]);
      close(in[1]);
      return;
    }
    const std::string port_s = std::to_string(port), count_s = std::to_string(count);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], STDIN_FILENO);
      dup2(out[1], STDOUT_FILENO);
      close(in[0]);
      close(in[1]);
      close(out[0]);
      close(out[1]);
      execl(YOUBOT_BENCH_VIEWERS, YOUBOT_BENCH_VIEWERS, "--port", port_s.c_str(), "--count", count_s.c_str(),
            "--nice", "19", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_ = in[1];
    from_ = out[0];
    if (pid_ < 0) {
      close(to_);
      close(from_);
      to_ = from_ = -1;
    }
  }
  ~ViewerProcess() {
    if (to_ >= 0) close(to_);
    if (from_ >= 0) close(from_);
    if (pid_ <= 0) return;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ViewerProcess(const ViewerProcess&) = delete;
  ViewerProcess& operator=(const ViewerProcess&) = delete;

  bool ok() const { return pid_ > 0 && to_ >= 0; }
  bool Send(const std::string& line) {
    const std::string l = line + "\n";
    return write(to_, l.data(), l.size()) == static_cast<ssize_t>(l.size());
  }
  // The next line of its stdout, or "" after `timeout`.
  std::string ReadLine(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (const size_t nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return "";
      pollfd p{from_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[512];
      const ssize_t n = read(from_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<size_t>(n));
    }
  }

 private:
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string buffer_;
};

// "report k=v k=v ..." -> {k: v}.
std::map<std::string, double> ParseReport(const std::string& line) {
  std::map<std::string, double> out;
  std::istringstream in(line);
  std::string word;
  in >> word;
  if (word != "report") return out;
  while (in >> word) {
    const size_t eq = word.find('=');
    if (eq != std::string::npos) out[word.substr(0, eq)] = std::atof(word.c_str() + eq + 1);
  }
  return out;
}

struct Phase {
  double rtf = 0;
  double fps = 0, pose_fps = 0, bytes_per_viewer = 0, full_grid_bytes = 0;
  double p50 = 0, p99 = 0;
  double gateway_cpu = 0;            // share of one core
  double viewer_cpu = 0;             // the viewer process, share of one core
  double server_cpu_per_sim_s = 0;   // the whole server process, CPU s per sim s
  double alive = 0;                  // viewers still connected at the end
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
  // Every phase measures the same work: a Reset to the default house, then the same
  // stretch of sim time of a new exploration from the start pose (the sim is deterministic
  // at speed 0), so the only difference between phases is the viewers.
  auto restart_exploration = [&]() -> bool {
    server::ResetSpec spec;
    spec.cancel_mission = true;
    return app.runner().Reset(std::move(spec), nullptr).ok();
  };
  auto start_exploration = [&]() -> bool {
    v1::Mission m;
    return app.runner()
        .StartMission(v1::EXPLORE, "", [] { return std::make_unique<server::ExploreTask>(0.0); }, &m)
        .ok();
  };
  // Blocks until the sim clock reaches `t` (or the deadline); false on the deadline.
  auto wait_sim = [&](double t, Clock::time_point deadline) {
    while (sim_time() < t) {
      if (Clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return true;
  };

  const std::vector<int> counts = {0, 1, 10, 50};
  const int rounds = options.quick ? 1 : 5;
  const double settle_sim_s = 2.0;                       // s of the exploration before the window
  const double window_sim_s = options.quick ? 30.0 : 60.0;  // s of sim time measured per phase
  std::vector<std::vector<Phase>> results(counts.size());
  bool ok = true;
  for (int round = 0; round < rounds && ok; ++round) {
    for (size_t k = 0; k < counts.size() && ok; ++k) {
      const size_t ci = (k + static_cast<size_t>(round)) % counts.size();
      const int n = counts[ci];
      if (!restart_exploration()) {
        std::fprintf(stderr, "dashboard bench: cannot reset the house\n");
        ok = false;
        break;
      }
      std::unique_ptr<ViewerProcess> viewers;
      if (n > 0) {
        viewers = std::make_unique<ViewerProcess>(app.http_port(), n);
        const std::string ready = viewers->ok() ? viewers->ReadLine(std::chrono::seconds(30)) : "";
        if (ready != "ready " + std::to_string(n)) {
          std::fprintf(stderr, "dashboard bench: the viewer process said '%s', not 'ready %d'\n", ready.c_str(), n);
          ok = false;
          break;
        }
      }
      // Let the initial frames (scene, full map) pass, start the exploration, and measure
      // the same window of it in every phase.
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      if (!start_exploration()) {
        std::fprintf(stderr, "dashboard bench: cannot start the exploration\n");
        ok = false;
        break;
      }
      const auto deadline = Clock::now() + std::chrono::seconds(120);
      const double start = sim_time();
      ok = wait_sim(start + settle_sim_s, deadline);
      if (viewers) viewers->Send("measure");
      const double s0 = sim_time();
      const double g0 = ThreadCpuSeconds(kGatewayThread);
      const double c0 = ProcessCpuSeconds();
      const auto w0 = Clock::now();
      ok = ok && wait_sim(s0 + window_sim_s, deadline);
      const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
      const double sim_s = sim_time() - s0;
      if (!ok) {
        std::fprintf(stderr, "dashboard bench: the sim did not advance %.0f s within the deadline\n", window_sim_s);
        break;
      }
      const double c = ProcessCpuSeconds() - c0;
      const double g = ThreadCpuSeconds(kGatewayThread) - g0;
      Phase ph;
      ph.rtf = sim_s / wall;
      ph.gateway_cpu = g / wall;
      if (sim_s > 0) ph.server_cpu_per_sim_s = c / sim_s;
      if (viewers) {
        viewers->Send("report");
        const auto r = ParseReport(viewers->ReadLine(std::chrono::seconds(30)));
        if (r.empty()) {
          std::fprintf(stderr, "dashboard bench: no report from the viewer process\n");
          ok = false;
          break;
        }
        auto at = [&](const char* key) {
          const auto it = r.find(key);
          return it == r.end() ? 0.0 : it->second;
        };
        ph.fps = at("fps");
        ph.pose_fps = at("pose_fps");
        ph.bytes_per_viewer = at("bytes_per_viewer");
        ph.full_grid_bytes = at("full_grid_bytes");
        ph.p50 = at("p50");
        ph.p99 = at("p99");
        ph.viewer_cpu = at("wall") > 0 ? at("cpu") / at("wall") : 0.0;
        ph.alive = at("alive");
      }
      results[ci].push_back(ph);
      viewers.reset();  // the process exits after its report; its sockets close
      const auto gone = Clock::now() + std::chrono::seconds(10);
      while (app.hub().viewers.load() > 0 && Clock::now() < gone)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  app.Stop();
  if (!ok) return false;

  auto med = [&](size_t ci, double Phase::*field) {
    std::vector<double> v;
    for (const Phase& p : results[ci]) v.push_back(p.*field);
    return Median(v);
  };
  const double rtf0 = med(0, &Phase::rtf);
  // Ratio to the 0-viewer phase of the same round, median over rounds.
  auto ratio_of = [&](size_t ci, double Phase::*field) {
    std::vector<double> v;
    for (size_t r = 0; r < results[ci].size() && r < results[0].size(); ++r)
      if (results[0][r].*field > 0) v.push_back(results[ci][r].*field / results[0][r].*field);
    return Median(v);
  };
  auto ratio = [&](size_t ci) { return ratio_of(ci, &Phase::rtf); };
  BenchTable table("Dashboard (default house at speed 0, viewers in a nice-19 process, " + std::to_string(rounds) +
                   " interleaved rounds; each phase the same " + std::to_string(static_cast<int>(window_sim_s)) +
                   " s of sim time of a new exploration; medians)");
  table.Add("real-time factor, 0 viewers", rtf0, "x");
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("real-time factor, " + std::to_string(counts[ci]) + " viewers", med(ci, &Phase::rtf), "x",
              "0 viewers", rtf0);
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("real-time factor ratio, " + std::to_string(counts[ci]) + " viewers / 0, same round",
              ratio(ci), "");
  const double cpu0 = med(0, &Phase::server_cpu_per_sim_s);
  table.Add("server CPU per sim second, 0 viewers", cpu0, "s/s");
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("server CPU per sim second, " + std::to_string(counts[ci]) + " viewers",
              med(ci, &Phase::server_cpu_per_sim_s), "s/s", "0 viewers", cpu0);
  for (size_t ci = 1; ci < counts.size(); ++ci)
    table.Add("server CPU per sim second ratio, " + std::to_string(counts[ci]) + " viewers / 0, same round",
              ratio_of(ci, &Phase::server_cpu_per_sim_s), "");
  for (size_t ci = 0; ci < counts.size(); ++ci) {
    const std::string of = ", " + std::to_string(counts[ci]) + " viewers";
    table.Add("gateway io thread CPU" + of, 100 * med(ci, &Phase::gateway_cpu), "% core");
    if (ci > 0) table.Add("viewer process CPU (nice 19)" + of, 100 * med(ci, &Phase::viewer_cpu), "% core");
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
  std::printf("per-round server CPU per sim second, 50 viewers / 0:");
  for (size_t r = 0; r < results[3].size() && r < results[0].size(); ++r)
    if (results[0][r].server_cpu_per_sim_s > 0)
      std::printf(" %.3f", results[3][r].server_cpu_per_sim_s / results[0][r].server_cpu_per_sim_s);
  std::printf("\nviewers still connected at the end of each 50-viewer phase:");
  for (const Phase& p : results[3]) std::printf(" %.0f", p.alive);
  std::printf("\n");
  return rtf0 > 0;
}

}  // namespace youbot::bench
