// libFuzzer target: what a dashboard client sends to the server's WebSocket gateway
// (server/dashboard/), read the way the gateway reads it.
//
// The first input byte picks the mode; the rest is what arrives on the connection:
//   even: the raw connection. The HTTP request is read with the gateway's header and body
//         limits; a plain GET goes through the gateway's own target resolution
//         (ResolveTarget, MimeType), an upgrade is accepted as a WebSocket.
//   odd:  a well-formed upgrade of /ws is accepted first, then the bytes are client
//         frames, read with the gateway's message limit. Every text message goes through
//         the same JSON parse as CommandHandler::Execute.
// Checked beyond "no crash, no sanitizer report": a resolved file always lies under the
// web or proto root, with no "." or ".." component and no empty file name.
//
// The command handler itself needs a running SimRunner, so its per-command validation
// is not reached here; everything before it is.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "server/dashboard/static_files.h"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;

// The gateway's limits (DashboardOptions defaults in server/dashboard/dashboard.h).
constexpr size_t kMaxWsMessage = 64 * 1024;
constexpr uint32_t kMaxHeader = 8 * 1024;
constexpr size_t kMaxBody = 64 * 1024;
constexpr int kMaxMessages = 64;

[[noreturn]] void Violation(const std::string& what) {
  std::fprintf(stderr, "ws_frame_fuzzer: %s\n", what.c_str());
  std::abort();
}

bool Under(const fs::path& file, const fs::path& root) {
  auto f = file.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++f) {
    if (f == file.end() || *f != *r) return false;
  }
  return f != file.end();
}

void CheckResolve(std::string_view target) {
  static const fs::path kWeb = "/srv/youbot/web";
  static const fs::path kProto = "/srv/youbot/proto";
  const auto file = youbot::server::dashboard::ResolveTarget(target, kWeb, kProto);
  if (!file) return;
  if (!Under(*file, kWeb) && !Under(*file, kProto)) {
    Violation("ResolveTarget left the roots: " + std::string(target) + " -> " + file->string());
  }
  for (const fs::path& part : *file) {
    if (part == "." || part == "..") {
      Violation("ResolveTarget kept a dot component: " + std::string(target) + " -> " +
                file->string());
    }
  }
  if (file->filename().empty()) Violation("ResolveTarget gave no file name: " + file->string());
  if (youbot::server::dashboard::MimeType(file->string()).empty()) Violation("empty MIME type");
}

// What CommandHandler::Execute does before it needs the sim: parse, object, id, command.
void InspectCommand(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return;
  if (auto it = j.find("id"); it != j.end()) {
    if (it->is_string()) {
      (void)it->get<std::string>().substr(0, 128);
    } else if (it->is_number()) {
      (void)it->dump();
    }
  }
  if (auto it = j.find("command"); it != j.end() && it->is_string()) {
    (void)it->get_ref<const std::string&>().size();
  }
}

http::request<http::string_body> UpgradeRequest() {
  http::request<http::string_body> req{http::verb::get, "/ws", 11};
  req.set(http::field::host, "127.0.0.1:8080");
  req.set(http::field::upgrade, "websocket");
  req.set(http::field::connection, "Upgrade");
  req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  req.set(http::field::sec_websocket_version, "13");
  return req;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool frames_only = (data[0] & 1) != 0;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);

  // The server end reads `input` then end-of-stream; what it writes lands in `client`.
  boost::asio::io_context ioc;
  beast::test::stream server(ioc);
  beast::test::stream client(ioc);
  server.connect(client);
  server.append(beast::string_view(input.data(), input.size()));
  client.close();

  websocket::stream<beast::test::stream&> ws(server);
  ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws.read_message_max(kMaxWsMessage);
  beast::error_code ec;
  if (frames_only) {
    ws.accept(UpgradeRequest(), ec);
  } else {
    beast::flat_buffer buffer;
    http::request_parser<http::string_body> parser;
    parser.header_limit(kMaxHeader);
    parser.body_limit(kMaxBody);
    http::read(server, buffer, parser, ec);
    if (ec) return 0;
    http::request<http::string_body> req = parser.release();
    const std::string_view target(req.target().data(), req.target().size());
    if (!websocket::is_upgrade(req)) {
      CheckResolve(target);
      return 0;
    }
    ws.accept(std::move(req), ec);
  }
  if (ec) return 0;

  beast::flat_buffer message;
  for (int i = 0; i < kMaxMessages; ++i) {
    ws.read(message, ec);
    if (ec) break;
    if (message.size() > kMaxWsMessage) Violation("a message above read_message_max was read");
    if (ws.got_text()) InspectCommand(beast::buffers_to_string(message.data()));
    message.consume(message.size());
  }
  return 0;
}
