// Shared helpers for the handlers: one unary call, one server stream.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_CALLS_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_CALLS_H_

#include <memory>
#include <string_view>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "clients/cpp/youbotctl/session.h"

namespace youbot::ctl {

// Calls one unary RPC with the session's token and deadline; throws RpcError on failure.
template <typename Stub, typename Request, typename Response>
Response Unary(Session& session, std::string_view rpc, Stub& stub,
               grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
               const Request& request) {
  auto context = session.Context();
  Response response;
  Check(rpc, (stub.*method)(context.get(), request, &response));
  return response;
}

// Reads a server stream until it ends, `on_message` returns false, or Ctrl-C. The last
// two end the stream early and count as success. Throws RpcError when the stream fails.
//   start(context) returns the std::unique_ptr<grpc::ClientReader<Response>>.
template <typename Response, typename Start, typename OnMessage>
void ReadStream(Session& session, std::string_view rpc, Start start, OnMessage on_message) {
  auto context = session.StreamContext();
  auto armed = session.interrupts().Arm();
  std::jthread canceler([&](std::stop_token stop) {
    if (session.interrupts().Wait(stop)) context->TryCancel();
  });
  std::unique_ptr<grpc::ClientReader<Response>> reader = start(context.get());
  Response message;
  bool stopped_early = false;
  while (reader->Read(&message)) {
    if (!on_message(message)) {
      stopped_early = true;
      context->TryCancel();
      while (reader->Read(&message)) {
      }
      break;
    }
  }
  grpc::Status status = reader->Finish();
  canceler.request_stop();
  canceler.join();
  if (stopped_early || session.interrupts().interrupted()) return;
  Check(rpc, status);
}

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_CALLS_H_
