#include "server/dashboard/static_files.h"

#include <vector>

namespace youbot::server::dashboard {
namespace {
int Hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}
}  // namespace

std::optional<std::string> PercentDecode(std::string_view in) {
  std::string out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return std::nullopt;
    const int hi = Hex(in[i + 1]), lo = Hex(in[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    const char c = static_cast<char>(hi * 16 + lo);
    if (c == '\0') return std::nullopt;
    out.push_back(c);
    i += 2;
  }
  return out;
}

std::optional<std::filesystem::path> ResolveTarget(std::string_view target,
                                                   const std::filesystem::path& web_root,
                                                   const std::filesystem::path& proto_root) {
  if (const size_t q = target.find_first_of("?#"); q != std::string_view::npos)
    target = target.substr(0, q);
  if (target.empty() || target.front() != '/' || target.size() > 1024) return std::nullopt;
  auto decoded = PercentDecode(target);
  if (!decoded) return std::nullopt;
  std::vector<std::string> segments;
  size_t start = 1;
  const std::string& path = *decoded;
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    std::string seg = path.substr(start, end - start);
    if (!seg.empty()) {
      if (seg.front() == '.') return std::nullopt;  // "..", "." and dot-files
      if (seg.find('\\') != std::string::npos || seg.find('\0') != std::string::npos)
        return std::nullopt;
      segments.push_back(std::move(seg));
    }
    start = end + 1;
  }
  std::filesystem::path root = web_root;
  size_t first = 0;
  if (!segments.empty() && segments[0] == "proto") {
    root = proto_root;
    first = 1;
  }
  std::filesystem::path out = root;
  for (size_t i = first; i < segments.size(); ++i) out /= segments[i];
  if (segments.size() == first || path.back() == '/') out /= "index.html";
  return out;
}

std::string_view MimeType(std::string_view path) {
  struct Entry {
    std::string_view ext, type;
  };
  static constexpr Entry kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".cjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".proto", "text/plain; charset=utf-8"},
      {".txt", "text/plain; charset=utf-8"},
      {".md", "text/plain; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
  };
  for (const auto& e : kTypes)
    if (EndsWith(path, e.ext)) return e.type;
  return "application/octet-stream";
}

}  // namespace youbot::server::dashboard
