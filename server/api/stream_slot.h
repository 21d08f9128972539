// StreamSlot: sends a Hub slot's snapshots to a gRPC writer at up to `rate_hz`, until the
// client leaves or the server shuts down. Sends the current snapshot first, if any.
#ifndef YOUBOT_SERVER_API_STREAM_SLOT_H_
#define YOUBOT_SERVER_API_STREAM_SLOT_H_

#include <algorithm>
#include <chrono>
#include <thread>

#include <grpcpp/server_context.h>
#include <grpcpp/support/sync_stream.h>

#include "server/runtime/hub.h"

namespace youbot::server::api {

template <class T>
grpc::Status StreamSlot(const Slot<T>& slot, const Hub& hub, double rate_hz,
                        grpc::ServerContext* ctx, grpc::ServerWriter<T>* writer) {
  using Clock = std::chrono::steady_clock;
  constexpr auto kPoll = std::chrono::milliseconds(100);  // how often cancellation is checked
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  uint64_t seen = 0;
  auto next = Clock::now();
  while (!ctx->IsCancelled() && !hub.closed()) {
    const auto now = Clock::now();
    if (now < next) {
      std::this_thread::sleep_for(std::min<Clock::duration>(next - now, kPoll));
      continue;
    }
    auto [value, version] = slot.WaitNewer(seen, now + kPoll, hub.closed_flag());
    if (version <= seen || !value) {
      seen = std::max(seen, version);
      continue;
    }
    seen = version;
    if (!writer->Write(*value)) break;
    next = std::max(next + period, Clock::now() - period);
  }
  return grpc::Status::OK;
}

}  // namespace youbot::server::api

#endif  // YOUBOT_SERVER_API_STREAM_SLOT_H_
