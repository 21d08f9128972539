#include "clients/cpp/youbotctl/session.h"

#include <array>
#include <iostream>

#include <google/protobuf/util/json_util.h>

namespace youbot::ctl {

std::string_view StatusCodeName(grpc::StatusCode code) {
  static constexpr std::array<std::string_view, 17> kNames = {
      "OK",          "CANCELLED",         "UNKNOWN",          "INVALID_ARGUMENT",
      "DEADLINE_EXCEEDED", "NOT_FOUND",   "ALREADY_EXISTS",   "PERMISSION_DENIED",
      "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE",
      "UNIMPLEMENTED", "INTERNAL",        "UNAVAILABLE",      "DATA_LOSS",
      "UNAUTHENTICATED"};
  auto index = static_cast<size_t>(code);
  return index < kNames.size() ? kNames[index] : "UNKNOWN_CODE";
}

RpcError::RpcError(std::string_view rpc, const grpc::Status& status)
    : std::runtime_error(std::string(StatusCodeName(status.error_code())) + ": " +
                         status.error_message() + " (" + std::string(rpc) + ")"),
      status_(status) {}

void Check(std::string_view rpc, const grpc::Status& status) {
  if (!status.ok()) throw RpcError(rpc, status);
}

namespace {
std::shared_ptr<grpc::ChannelCredentials> Credentials(const SessionOptions& options) {
  if (!options.tls && options.tls_ca_pem.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = options.tls_ca_pem;  // empty: the system's roots
  return grpc::SslCredentials(ssl);
}
}  // namespace

Session::Session(SessionOptions options, Interrupts& interrupts)
    : options_(std::move(options)),
      interrupts_(interrupts),
      channel_(grpc::CreateChannel(options_.target, Credentials(options_))),
      robot_(v1::RobotService::NewStub(channel_)),
      simulation_(v1::SimulationService::NewStub(channel_)),
      missions_(v1::MissionService::NewStub(channel_)),
      maps_(v1::MapService::NewStub(channel_)),
      health_(grpc::health::v1::Health::NewStub(channel_)) {}

std::unique_ptr<grpc::ClientContext> Session::StreamContext() const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!options_.token.empty()) {
    context->AddMetadata("authorization", "Bearer " + options_.token);
  }
  return context;
}

std::unique_ptr<grpc::ClientContext> Session::Context(std::chrono::milliseconds deadline) const {
  auto context = StreamContext();
  context->set_deadline(std::chrono::system_clock::now() + deadline);
  return context;
}

std::unique_ptr<grpc::ClientContext> Session::Context() const {
  return Context(options_.deadline);
}

void Session::PrintJson(const google::protobuf::Message& message) const {
  google::protobuf::util::JsonPrintOptions json;
  json.preserve_proto_field_names = true;
  json.always_print_primitive_fields = true;
  std::string out;
  if (auto status = google::protobuf::util::MessageToJsonString(message, &out, json);
      !status.ok()) {
    out = "{}";
  }
  std::cout << out << std::endl;
}

void Session::PrintText(const std::string& text) const {
  std::cout << text;
  if (!text.empty() && text.back() != '\n') std::cout << '\n';
  std::cout.flush();
}

}  // namespace youbot::ctl
