// LoadGen: a bounded load on a youbot-server over loopback — concurrent GetState callers,
// StreamMap subscribers and dashboard WebSocket viewers — for a fixed wall-clock time.
// Used by the load test (youbot-load against the real binary) and by `make bench` (suite
// "api", in-process). Every call has a deadline and every thread ends at the stop time.
#ifndef YOUBOT_TESTS_LOAD_LOAD_GEN_H_
#define YOUBOT_TESTS_LOAD_LOAD_GEN_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace youbot::load {

struct LoadSpec {
  std::string grpc_target = "127.0.0.1:50051";
  int http_port = 0;             // dashboard port for the viewers; 0 = no viewers
  int getstate_callers = 200;    // threads calling GetState back to back
  int map_subscribers = 20;      // StreamMap streams
  double map_rate_hz = 20.0;     // max_rate_hz each subscriber asks for
  int ws_viewers = 50;           // dashboard WebSocket viewers
  double duration_s = 10.0;      // wall seconds of load
  int channels = 8;              // gRPC connections the callers spread over
  double call_deadline_s = 10.0; // per GetState call
};

struct LoadResult {
  double wall_s = 0.0;
  // GetState
  uint64_t getstate_ok = 0;
  std::vector<double> getstate_latency_ms;  // every successful call
  // StreamMap
  uint64_t map_messages = 0;
  int map_streams_opened = 0;    // got at least one snapshot
  double map_rate_per_subscriber = 0.0;  // messages/s, mean over subscribers
  // Dashboard viewers
  int ws_connected = 0;
  uint64_t ws_frames = 0;
  uint64_t ws_bytes = 0;
  std::vector<std::string> ws_errors;  // connect/handshake failures and unexpected drops
  // Non-OK gRPC statuses by code name (e.g. "RESOURCE_EXHAUSTED"), with one sample message each.
  std::map<std::string, uint64_t> errors;
  std::map<std::string, std::string> error_samples;

  double getstate_throughput() const { return wall_s > 0 ? getstate_ok / wall_s : 0.0; }
  // Errors other than RESOURCE_EXHAUSTED (the expected answer to too much load).
  uint64_t unexpected_errors() const;
  std::string Json() const;  // a one-line summary
};

LoadResult RunLoad(const LoadSpec& spec);

double Percentile(std::vector<double> v, double q);

}  // namespace youbot::load

#endif  // YOUBOT_TESTS_LOAD_LOAD_GEN_H_
