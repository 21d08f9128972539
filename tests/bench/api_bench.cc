// API: what gRPC callers get and what they cost the sim. The whole server runs in-process
// at speed 0 (as fast as possible) exploring the default house; gRPC clients connect over
// loopback. Phases, in order: idle, GetState with 1 caller, with 200 callers, StreamMap to
// 1 subscriber, to 20 subscribers, the full load (200 callers + 20 subscribers + 50
// dashboard viewers), idle again. An exploration runs in every phase (a new one on a rebuilt
// default house whenever the last has ended), so the map keeps changing. The real-time
// factor of each phase is sim time over wall time; the idle baseline is the mean of the
// two idle phases.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "server/app/server_app.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"
#include "tests/load/load_gen.h"
#include "youbot/v1/mission.grpc.pb.h"
#include "youbot/v1/simulation.grpc.pb.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;

double SimTime(server::ServerApp& app) {
  auto st = app.hub().status.Get();
  return st ? st->sim_time() : 0.0;
}

struct Phase {
  load::LoadResult load;
  double rtf = 0.0;
};

// Keeps an exploration running, so the map changes during every phase: when the last one
// has ended, rebuilds the default house and starts another.
bool EnsureExploring(server::ServerApp& app, v1::MissionService::Stub& missions,
                     v1::SimulationService::Stub& sim) {
  auto state = app.hub().state.Get();
  if (state && !state->active_mission_id().empty()) return true;
  {
    grpc::ClientContext ctx;
    v1::ResetRequest req;
    req.set_default_house(true);
    req.set_cancel_mission(true);
    v1::ResetResponse resp;
    if (grpc::Status st = sim.Reset(&ctx, req, &resp); !st.ok()) {
      std::fprintf(stderr, "api bench: Reset: %s\n", st.error_message().c_str());
      return false;
    }
  }
  grpc::ClientContext ctx;
  v1::ExploreRequest req;
  req.set_max_duration(3600);
  v1::Mission m;
  if (grpc::Status st = missions.Explore(&ctx, req, &m); !st.ok()) {
    std::fprintf(stderr, "api bench: Explore: %s\n", st.error_message().c_str());
    return false;
  }
  return true;
}

Phase Measure(server::ServerApp& app, load::LoadSpec spec) {
  Phase p;
  const double s0 = SimTime(app);
  const auto t0 = Clock::now();
  if (spec.getstate_callers + spec.map_subscribers + spec.ws_viewers == 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(spec.duration_s));
    p.load.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  } else {
    p.load = load::RunLoad(spec);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  p.rtf = wall > 0 ? (SimTime(app) - s0) / wall : 0.0;
  return p;
}

}  // namespace

bool RunApi(const BenchOptions& options) {
  server::ServerConfig config;
  config.scenario_path = options.default_house;
  config.default_scenario_path = options.default_house;
  config.web_root = options.source_dir + "/web";
  config.proto_root = options.source_dir + "/proto";
  config.speed = 0.0;
  config.grpc_port = 0;
  config.http_port = 0;
  config.max_streams = 128;
  server::ServerApp app(config);
  std::string error;
  if (!app.Start(&error)) {
    std::fprintf(stderr, "api bench: %s\n", error.c_str());
    return false;
  }
  const std::string target = "127.0.0.1:" + std::to_string(app.grpc_port());
  auto channel = grpc::CreateChannel(target, grpc::InsecureChannelCredentials());
  auto missions = v1::MissionService::NewStub(channel);
  auto sim = v1::SimulationService::NewStub(channel);
  bool exploring = true;
  auto measure = [&](const load::LoadSpec& spec) {
    exploring = EnsureExploring(app, *missions, *sim) && exploring;
    return Measure(app, spec);
  };
  const double d = options.quick ? 1.5 : 5.0;
  load::LoadSpec none;
  none.grpc_target = target;
  none.getstate_callers = none.map_subscribers = none.ws_viewers = 0;
  none.duration_s = d;
  auto with = [&](int callers, int subscribers, int viewers) {
    load::LoadSpec s = none;
    s.getstate_callers = callers;
    s.map_subscribers = subscribers;
    s.ws_viewers = viewers;
    s.http_port = viewers > 0 ? app.http_port() : 0;
    return s;
  };

  const Phase idle_a = measure(none);
  const Phase one = measure(with(1, 0, 0));
  const Phase many = measure(with(200, 0, 0));
  const Phase sub1 = measure(with(0, 1, 0));
  const Phase sub20 = measure(with(0, 20, 0));
  const Phase full = measure(with(200, 20, 50));
  const Phase idle_b = measure(none);
  missions.reset();
  sim.reset();
  channel.reset();
  app.Stop();

  const double idle_rtf = 0.5 * (idle_a.rtf + idle_b.rtf);
  BenchTable t("api: gRPC callers on loopback during an exploration (speed 0)");
  auto p50 = [](const Phase& p) { return load::Percentile(p.load.getstate_latency_ms, 0.5); };
  auto p99 = [](const Phase& p) { return load::Percentile(p.load.getstate_latency_ms, 0.99); };
  t.Add("GetState p50, 1 caller", p50(one), "ms");
  t.Add("GetState p99, 1 caller", p99(one), "ms");
  t.Add("GetState throughput, 1 caller", one.load.getstate_throughput(), "calls/s");
  t.Add("GetState p50, 200 callers", p50(many), "ms", "1 caller", p50(one));
  t.Add("GetState p99, 200 callers", p99(many), "ms", "1 caller", p99(one));
  t.Add("GetState throughput, 200 callers", many.load.getstate_throughput(), "calls/s", "1 caller",
        one.load.getstate_throughput());
  t.Add("StreamMap rate per subscriber, 20 subscribers", sub20.load.map_rate_per_subscriber, "msg/s",
        "1 subscriber", sub1.load.map_rate_per_subscriber);
  t.Add("StreamMap streams served, 20 subscribers", sub20.load.map_streams_opened, "of 20");
  t.Add("GetState p99 under full load", p99(full), "ms", "200 callers alone", p99(many));
  t.Add("StreamMap rate per subscriber under full load", full.load.map_rate_per_subscriber, "msg/s",
        "20 subscribers alone", sub20.load.map_rate_per_subscriber);
  t.Add("dashboard viewers connected under full load", full.load.ws_connected, "of 50");
  t.Add("real-time factor, GetState 200 callers", many.rtf, "x", "idle", idle_rtf);
  t.Add("real-time factor, StreamMap 20 subscribers", sub20.rtf, "x", "idle", idle_rtf);
  t.Add("real-time factor, full load (200 + 20 + 50)", full.rtf, "x", "idle", idle_rtf);
  uint64_t exhausted = 0, unexpected = 0;
  for (const Phase* p : {&one, &many, &sub1, &sub20, &full}) {
    unexpected += p->load.unexpected_errors();
    auto it = p->load.errors.find("RESOURCE_EXHAUSTED");
    if (it != p->load.errors.end()) exhausted += it->second;
  }
  t.Add("RESOURCE_EXHAUSTED answers, all phases", static_cast<double>(exhausted), "calls");
  t.Add("other errors, all phases", static_cast<double>(unexpected), "calls");
  t.Print();
  for (const Phase* p : {&one, &many, &sub1, &sub20, &full})
    for (const auto& [code, message] : p->load.error_samples)
      std::fprintf(stderr, "api bench: %s, e.g. \"%s\"\n", code.c_str(), message.c_str());
  return unexpected == 0 && exploring;
}

}  // namespace youbot::bench
