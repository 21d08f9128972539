#include "tests/load/load_gen.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <grpcpp/grpcpp.h>

#include "youbot/v1/map.grpc.pb.h"
#include "youbot/v1/robot.grpc.pb.h"

namespace youbot::load {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

std::string CodeName(grpc::StatusCode code) {
  static const char* kNames[] = {"OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED",
                                 "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED",
                                 "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED",
                                 "INTERNAL", "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  const auto i = static_cast<size_t>(code);
  return i < std::size(kNames) ? kNames[i] : "CODE_" + std::to_string(i);
}

// Errors seen by one thread, merged at the end.
struct ErrorLog {
  std::map<std::string, uint64_t> counts;
  std::map<std::string, std::string> samples;
  void Add(const grpc::Status& st) {
    const std::string name = CodeName(st.error_code());
    ++counts[name];
    samples.emplace(name, st.error_message());
  }
};

std::chrono::system_clock::time_point Deadline(double s) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(s));
}

class Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  Viewer(net::io_context& ioc, const std::atomic<bool>& stopping) : ws_(ioc), stopping_(stopping) {}

  void Start(int port) {
    auto self = shared_from_this();
    ws_.next_layer().async_connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)),
        [self](beast::error_code ec) {
          if (ec) return self->Fail("connect: " + ec.message());
          self->ws_.async_handshake("127.0.0.1", "/ws", [self](beast::error_code ec2) {
            if (ec2) return self->Fail("handshake: " + ec2.message());
            self->connected = true;
            self->Read();
          });
        });
  }

  void Close() {
    beast::error_code ignored;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ignored);
    ws_.next_layer().close(ignored);
  }

  bool connected = false;
  uint64_t frames = 0, bytes = 0;
  std::string error;

 private:
  void Read() {
    auto self = shared_from_this();
    ws_.async_read(buffer_, [self](beast::error_code ec, size_t n) {
      if (ec) return self->Fail("read: " + ec.message());
      ++self->frames;
      self->bytes += n;
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }
  void Fail(const std::string& what) {
    if (!stopping_.load() && error.empty()) error = what;
  }

  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buffer_;
  const std::atomic<bool>& stopping_;
};

}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

uint64_t LoadResult::unexpected_errors() const {
  uint64_t n = 0;
  for (const auto& [code, count] : errors)
    if (code != "RESOURCE_EXHAUSTED") n += count;
  return n + ws_errors.size();
}

std::string LoadResult::Json() const {
  std::ostringstream o;
  o.precision(6);
  o << "{\"wall_s\": " << wall_s << ", \"getstate_ok\": " << getstate_ok
    << ", \"getstate_per_s\": " << getstate_throughput()
    << ", \"getstate_p50_ms\": " << Percentile(getstate_latency_ms, 0.5)
    << ", \"getstate_p99_ms\": " << Percentile(getstate_latency_ms, 0.99)
    << ", \"map_messages\": " << map_messages << ", \"map_streams_opened\": " << map_streams_opened
    << ", \"map_rate_per_subscriber\": " << map_rate_per_subscriber << ", \"ws_connected\": " << ws_connected
    << ", \"ws_frames\": " << ws_frames << ", \"ws_bytes\": " << ws_bytes << ", \"ws_errors\": [";
  for (size_t i = 0; i < ws_errors.size(); ++i) o << (i ? ", " : "") << '"' << ws_errors[i] << '"';
  o << "], \"errors\": {";
  bool first = true;
  for (const auto& [code, count] : errors) {
    o << (first ? "" : ", ") << '"' << code << "\": " << count;
    first = false;
  }
  o << "}, \"unexpected_errors\": " << unexpected_errors() << "}";
  return o.str();
}

LoadResult RunLoad(const LoadSpec& spec) {
  LoadResult result;
  const int n_channels = std::max(1, spec.channels);
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < n_channels; ++i) {
    grpc::ChannelArguments args;
    args.SetInt("youbot.load.channel", i);  // distinct args: a connection of its own
    args.SetMaxReceiveMessageSize(64 << 20);
    channels.push_back(grpc::CreateCustomChannel(spec.grpc_target, grpc::InsecureChannelCredentials(), args));
  }
  for (auto& ch : channels) ch->WaitForConnected(Deadline(10));

  std::atomic<bool> stopping{false};
  const auto t0 = Clock::now();
  const auto stop_at = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(spec.duration_s));
  std::mutex mu;

  // Dashboard viewers: one io thread.
  net::io_context ioc;
  std::vector<std::shared_ptr<Viewer>> viewers;
  if (spec.http_port > 0)
    for (int i = 0; i < spec.ws_viewers; ++i) {
      viewers.push_back(std::make_shared<Viewer>(ioc, stopping));
      viewers.back()->Start(spec.http_port);
    }
  net::steady_timer stop_timer(ioc, stop_at);
  stop_timer.async_wait([&](beast::error_code) {
    stopping = true;
    for (auto& v : viewers) v->Close();
  });
  std::thread io([&] { ioc.run(); });

  // StreamMap subscribers.
  std::vector<std::unique_ptr<grpc::ClientContext>> map_contexts(spec.map_subscribers);
  std::vector<uint64_t> map_counts(spec.map_subscribers, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < spec.map_subscribers; ++i) {
    map_contexts[i] = std::make_unique<grpc::ClientContext>();
    threads.emplace_back([&, i] {
      auto stub = v1::MapService::NewStub(channels[i % n_channels]);
      v1::StreamMapRequest req;
      req.set_max_rate_hz(spec.map_rate_hz);
      map_contexts[i]->set_deadline(Deadline(spec.duration_s + 30));
      auto reader = stub->StreamMap(map_contexts[i].get(), req);
      v1::MapSnapshot snap;
      uint64_t n = 0;
      while (reader->Read(&snap)) ++n;
      const grpc::Status st = reader->Finish();
      std::lock_guard lock(mu);
      map_counts[i] = n;
      if (!st.ok() && !(stopping && st.error_code() == grpc::StatusCode::CANCELLED)) {
        ErrorLog log;
        log.Add(st);
        for (auto& [k, c] : log.counts) result.errors[k] += c;
        for (auto& [k, m] : log.samples) result.error_samples.emplace(k, m);
      }
    });
  }

  // GetState callers.
  for (int i = 0; i < spec.getstate_callers; ++i) {
    threads.emplace_back([&, i] {
      auto stub = v1::RobotService::NewStub(channels[i % n_channels]);
      std::vector<double> lat;
      lat.reserve(4096);
      ErrorLog log;
      v1::GetStateRequest req;
      v1::RobotState state;
      while (Clock::now() < stop_at) {
        grpc::ClientContext ctx;
        ctx.set_deadline(Deadline(spec.call_deadline_s));
        const auto a = Clock::now();
        const grpc::Status st = stub->GetState(&ctx, req, &state);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - a).count();
        if (st.ok()) {
          lat.push_back(ms);
        } else {
          log.Add(st);
          if (st.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));  // back off as a client should
        }
      }
      std::lock_guard lock(mu);
      result.getstate_ok += lat.size();
      result.getstate_latency_ms.insert(result.getstate_latency_ms.end(), lat.begin(), lat.end());
      for (auto& [k, c] : log.counts) result.errors[k] += c;
      for (auto& [k, m] : log.samples) result.error_samples.emplace(k, m);
    });
  }

  std::this_thread::sleep_until(stop_at);
  stopping = true;
  for (auto& ctx : map_contexts) ctx->TryCancel();
  for (auto& t : threads) t.join();
  result.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  io.join();

  for (int i = 0; i < spec.map_subscribers; ++i) {
    result.map_messages += map_counts[i];
    if (map_counts[i] > 0) ++result.map_streams_opened;
  }
  if (spec.map_subscribers > 0)
    result.map_rate_per_subscriber =
        static_cast<double>(result.map_messages) / spec.map_subscribers / std::max(1e-9, spec.duration_s);
  for (auto& v : viewers) {
    if (v->connected) ++result.ws_connected;
    result.ws_frames += v->frames;
    result.ws_bytes += v->bytes;
    if (!v->error.empty()) result.ws_errors.push_back(v->error);
  }
  return result;
}

}  // namespace youbot::load
