// TokenAuth: the optional bearer token that guards every call that moves the robot or
// changes the sim (gRPC metadata "authorization: Bearer <token>", or a dashboard
// command's "token"). Comparison takes the same time whatever the input.
#ifndef YOUBOT_SERVER_RUNTIME_TOKEN_AUTH_H_
#define YOUBOT_SERVER_RUNTIME_TOKEN_AUTH_H_

#include <cstddef>
#include <string>
#include <string_view>

#include <grpcpp/support/status.h>

namespace youbot::server {

class TokenAuth {
 public:
  TokenAuth() = default;
  explicit TokenAuth(std::string token) : token_(std::move(token)) {}

  bool enabled() const { return !token_.empty(); }

  // Constant-time equality of `candidate` with the token (time depends only on lengths
  // up to the token's, never on where the bytes differ).
  bool Matches(std::string_view candidate) const {
    const size_t n = token_.size();
    unsigned char diff = candidate.size() == n ? 0 : 1;
    for (size_t i = 0; i < n; ++i) {
      const unsigned char c = i < candidate.size() ? static_cast<unsigned char>(candidate[i]) : 0;
      diff |= static_cast<unsigned char>(c ^ static_cast<unsigned char>(token_[i]));
    }
    return diff == 0;
  }

  // Checks a raw token (dashboard JSON). `present` is false when none was sent.
  grpc::Status CheckToken(bool present, std::string_view candidate) const {
    if (!enabled()) return grpc::Status::OK;
    if (!present || candidate.empty())
      return {grpc::StatusCode::UNAUTHENTICATED,
              "this call needs the server's token: send it as 'authorization: Bearer <token>'"};
    if (!Matches(candidate))
      return {grpc::StatusCode::UNAUTHENTICATED,
              "the token does not match the server's --token; check it and retry"};
    return grpc::Status::OK;
  }

  // Checks an authorization header value ("Bearer <token>"); `present` false when absent.
  grpc::Status CheckAuthorization(bool present, std::string_view value) const {
    if (!enabled()) return grpc::Status::OK;
    if (!present)
      return {grpc::StatusCode::UNAUTHENTICATED,
              "missing 'authorization' metadata: send 'authorization: Bearer <token>'"};
    constexpr std::string_view kScheme = "bearer ";
    if (value.size() < kScheme.size() || !EqualsIgnoreCase(value.substr(0, kScheme.size()), kScheme))
      return {grpc::StatusCode::UNAUTHENTICATED,
              "the 'authorization' metadata must be 'Bearer <token>'"};
    std::string_view token = value.substr(kScheme.size());
    while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
    while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
    return CheckToken(true, token);
  }

 private:
  static bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
      char x = a[i], y = b[i];
      if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
      if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
      if (x != y) return false;
    }
    return true;
  }
  std::string token_;
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_RUNTIME_TOKEN_AUTH_H_
