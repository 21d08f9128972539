// grpc_util: what every gRPC handler shares — the token check on metadata, the cap on
// concurrent streams, and field validation with messages that name the field.
#ifndef YOUBOT_SERVER_API_GRPC_UTIL_H_
#define YOUBOT_SERVER_API_GRPC_UTIL_H_

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include "server/runtime/token_auth.h"

namespace youbot::server::api {

// Checks "authorization: Bearer <token>" on the call.
inline grpc::Status CheckAuth(const TokenAuth& auth, const grpc::ServerContext* ctx) {
  if (!auth.enabled()) return grpc::Status::OK;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) return auth.CheckAuthorization(false, {});
  return auth.CheckAuthorization(true, std::string_view(it->second.data(), it->second.size()));
}

// Counts open long-lived calls (streams, waits); RESOURCE_EXHAUSTED beyond the cap.
class StreamLimiter {
 public:
  explicit StreamLimiter(int max) : max_(max) {}
  class Lease {
   public:
    explicit Lease(StreamLimiter* owner) : owner_(owner) {}
    Lease(Lease&& o) noexcept : owner_(o.owner_) { o.owner_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      if (owner_) owner_->open_.fetch_sub(1);
    }
    bool ok() const { return owner_ != nullptr; }

   private:
    StreamLimiter* owner_;
  };
  Lease Acquire() {
    if (open_.fetch_add(1) >= max_) {
      open_.fetch_sub(1);
      return Lease(nullptr);
    }
    return Lease(this);
  }
  grpc::Status Exhausted() const {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "too many open streams (limit " + std::to_string(max_) +
                "); close one and retry"};
  }
  int open() const { return open_.load(); }

 private:
  const int max_;
  std::atomic<int> open_{0};
};

inline grpc::Status Invalid(const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, message};
}

// `field` must be finite and within [lo, hi].
inline grpc::Status CheckRange(const std::string& field, double v, double lo, double hi,
                               const char* unit) {
  if (!std::isfinite(v)) return Invalid(field + " must be a finite number");
  if (v < lo || v > hi)
    return Invalid(field + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) +
                   ", " + std::to_string(hi) + "] " + unit);
  return grpc::Status::OK;
}

inline grpc::Status CheckLength(const std::string& field, const std::string& v, size_t max) {
  if (v.size() > max)
    return Invalid(field + " is " + std::to_string(v.size()) + " bytes; at most " +
                   std::to_string(max) + " are allowed");
  return grpc::Status::OK;
}

// A stream's max_rate_hz: 0 -> default, above max -> max, negative/NaN -> INVALID_ARGUMENT.
inline grpc::Status StreamRate(double requested, double def, double max, double* rate) {
  if (!std::isfinite(requested) || requested < 0)
    return Invalid("max_rate_hz must be a finite number >= 0 (0 = the default " +
                   std::to_string(def) + " Hz)");
  *rate = requested == 0 ? def : std::min(requested, max);
  return grpc::Status::OK;
}

}  // namespace youbot::server::api

#endif  // YOUBOT_SERVER_API_GRPC_UTIL_H_
