// youbot-load: puts a bounded load on a running youbot-server over loopback and prints
// one JSON line of figures. Exit code 0 when every caller, subscriber and viewer was
// served, with no error responses other than RESOURCE_EXHAUSTED; 1 otherwise; 2 usage.
//
//   youbot-load --target 127.0.0.1:50051 --http-port 8080 [--callers 200] [--subscribers 20]
//               [--viewers 50] [--duration 10] [--channels 8]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tests/load/load_gen.h"

namespace {
bool Number(const char* s, double lo, double hi, double* out) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi)) return false;
  *out = v;
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  youbot::load::LoadSpec spec;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help") {
      std::printf("usage: youbot-load --target HOST:PORT [--http-port N] [--callers N] [--subscribers N]\n"
                  "                   [--viewers N] [--duration S] [--channels N] [--map-rate HZ]\n");
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "youbot-load: %s needs a value\n", flag.c_str());
      return 2;
    }
    const char* value = argv[++i];
    double v = 0;
    bool ok = true;
    if (flag == "--target") spec.grpc_target = value;
    else if (flag == "--http-port") ok = Number(value, 0, 65535, &v), spec.http_port = static_cast<int>(v);
    else if (flag == "--callers") ok = Number(value, 0, 2000, &v), spec.getstate_callers = static_cast<int>(v);
    else if (flag == "--subscribers") ok = Number(value, 0, 500, &v), spec.map_subscribers = static_cast<int>(v);
    else if (flag == "--viewers") ok = Number(value, 0, 1000, &v), spec.ws_viewers = static_cast<int>(v);
    else if (flag == "--duration") ok = Number(value, 0.1, 600, &v), spec.duration_s = v;
    else if (flag == "--channels") ok = Number(value, 1, 256, &v), spec.channels = static_cast<int>(v);
    else if (flag == "--map-rate") ok = Number(value, 0, 100, &v), spec.map_rate_hz = v;
    else {
      std::fprintf(stderr, "youbot-load: unknown flag %s\n", flag.c_str());
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "youbot-load: bad value '%s' for %s\n", value, flag.c_str());
      return 2;
    }
  }
  if (spec.http_port == 0) spec.ws_viewers = 0;
  const youbot::load::LoadResult r = youbot::load::RunLoad(spec);
  std::printf("%s\n", r.Json().c_str());
  for (const auto& [code, message] : r.error_samples)
    std::fprintf(stderr, "youbot-load: %s, e.g. \"%s\"\n", code.c_str(), message.c_str());
  for (const auto& e : r.ws_errors) std::fprintf(stderr, "youbot-load: viewer %s\n", e.c_str());
  const bool served = r.unexpected_errors() == 0 && r.ws_connected == spec.ws_viewers &&
                      r.map_streams_opened == spec.map_subscribers &&
                      (spec.getstate_callers == 0 || r.getstate_ok > 0);
  return served ? 0 : 1;
}
