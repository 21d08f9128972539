#include "server/app/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace youbot::server {
namespace {

bool ParseInt(const std::string& s, long lo, long hi, long* out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool ParseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::string Trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Reads a PEM file of at most 1 MiB that holds a "-----BEGIN ...<kind>-----" block.
bool ReadPem(const std::string& path, const std::string& kind, std::string* out, std::string* error) {
  const std::string flag = kind == "CERTIFICATE" ? "--tls-cert" : "--tls-key";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot read " + flag + " '" + path + "'";
    return false;
  }
  constexpr size_t kMaxPem = 1 << 20;
  std::string text(kMaxPem + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxPem) {
    *error = flag + " '" + path + "' is larger than 1 MiB; is it a PEM file?";
    return false;
  }
  const size_t begin = text.find("-----BEGIN ");
  const size_t line_end = begin == std::string::npos ? begin : text.find("-----", begin + 11);
  if (begin == std::string::npos || line_end == std::string::npos ||
      text.substr(begin, line_end - begin).find(kind) == std::string::npos) {
    *error = flag + " '" + path + "' holds no PEM " + kind + " block";
    return false;
  }
  *out = std::move(text);
  return true;
}

}  // namespace

std::string Usage(const FlagDefaults& d) {
  std::ostringstream o;
  o << "Usage: youbot-server [flags]\n"
       "Runs the simulated youBot with its autonomy, served over gRPC and a web dashboard.\n\n"
       "  --scenario PATH     scenario JSON file (default " << d.scenario_path << ")\n"
       "  --seed N            a generated house (seed N) instead of --scenario\n"
       "  --mode MODE         localization: gps_always | gps_periodic | none (default: the scenario's)\n"
       "  --speed X           real-time factor: 1 = real time, 0 = as fast as possible (default 1)\n"
       "  --bind ADDR         address both servers listen on (default 127.0.0.1)\n"
       "  --grpc-port N       gRPC port, 0 = any free port (default 50051)\n"
       "  --http-port N       dashboard port, 0 = any free port, -1 = no dashboard (default 8080)\n"
       "  --token T           bearer token required by every call that moves the robot or changes the sim\n"
       "  --token-file F      read the token from file F (first line, trimmed)\n"
       "  --tls-cert F        PEM certificate (chain) file: gRPC and the dashboard (HTTPS, WSS) serve TLS\n"
       "                      (needs --tls-key)\n"
       "  --tls-key F         PEM private key file of --tls-cert\n"
       "  --web-root DIR      dashboard files (default " << d.web_root << ")\n"
       "  --proto-root DIR    .proto files served under /proto/ (default " << d.proto_root << ")\n"
       "  --scenario-root DIR ResetRequest.scenario_path must lie below DIR (repeatable; default: any path)\n"
       "  --help              this text\n";
  return o.str();
}

FlagResult ParseFlags(const std::vector<std::string>& args, const FlagDefaults& defaults) {
  FlagResult r;
  ServerConfig& c = r.config;
  c.scenario_path = defaults.scenario_path;
  c.default_scenario_path = defaults.scenario_path;
  c.web_root = defaults.web_root;
  c.proto_root = defaults.proto_root;
  auto fail = [&](const std::string& message) {
    r.outcome = FlagResult::Outcome::kError;
    r.error = message;
    return r;
  };
  std::string token_file, tls_cert_file, tls_key_file;
  bool have_token = false;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    std::string value;
    bool has_value = false;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_value = true;
    }
    if (flag == "--help" || flag == "-h") {
      r.outcome = FlagResult::Outcome::kHelp;
      return r;
    }
    static const char* kValued[] = {"--scenario", "--seed", "--mode", "--speed", "--bind",
                                    "--grpc-port", "--http-port", "--token", "--token-file",
                                    "--tls-cert", "--tls-key",
                                    "--web-root", "--proto-root", "--scenario-root"};
    bool known = false;
    for (const char* k : kValued) known = known || flag == k;
    if (!known) return fail("unknown flag '" + args[i] + "'");
    if (!has_value) {
      if (i + 1 >= args.size()) return fail(flag + " needs a value");
      value = args[++i];
    }
    long n = 0;
    if (flag == "--scenario") {
      if (value.empty()) return fail("--scenario needs a file path");
      c.scenario_path = value;
    } else if (flag == "--seed") {
      if (!ParseInt(value, 0, 4294967295L, &n)) return fail("--seed must be a whole number in [0, 4294967295]");
      c.seed = static_cast<uint32_t>(n);
    } else if (flag == "--mode") {
      if (value == "gps_always") c.mode = sim::LocalizationMode::kGpsAlways;
      else if (value == "gps_periodic") c.mode = sim::LocalizationMode::kGpsPeriodic;
      else if (value == "none") c.mode = sim::LocalizationMode::kNone;
      else return fail("--mode must be gps_always, gps_periodic or none, not '" + value + "'");
    } else if (flag == "--speed") {
      if (!ParseDouble(value, &c.speed) || c.speed < 0 || c.speed > 1000)
        return fail("--speed must be a number in [0, 1000] (0 = as fast as possible)");
    } else if (flag == "--bind") {
      if (value.empty()) return fail("--bind needs an IP address");
      c.bind = value;
    } else if (flag == "--grpc-port") {
      if (!ParseInt(value, 0, 65535, &n)) return fail("--grpc-port must be in [0, 65535]");
      c.grpc_port = static_cast<int>(n);
    } else if (flag == "--http-port") {
      if (!ParseInt(value, -1, 65535, &n)) return fail("--http-port must be in [-1, 65535]");
      c.http_port = static_cast<int>(n);
    } else if (flag == "--token") {
      if (value.empty()) return fail("--token must not be empty");
      c.token = value;
      have_token = true;
    } else if (flag == "--token-file") {
      token_file = value;
    } else if (flag == "--tls-cert") {
      if (value.empty()) return fail("--tls-cert needs a PEM file");
      tls_cert_file = value;
    } else if (flag == "--tls-key") {
      if (value.empty()) return fail("--tls-key needs a PEM file");
      tls_key_file = value;
    } else if (flag == "--web-root") {
      c.web_root = value;
    } else if (flag == "--proto-root") {
      c.proto_root = value;
    } else if (flag == "--scenario-root") {
      c.scenario_roots.push_back(value);
    }
  }
  if (!token_file.empty()) {
    if (have_token) return fail("give --token or --token-file, not both");
    std::ifstream in(token_file);
    if (!in) return fail("cannot read --token-file '" + token_file + "'");
    std::string line;
    std::getline(in, line);
    c.token = Trim(line);
    if (c.token.empty()) return fail("--token-file '" + token_file + "' holds no token");
  }
  if (tls_cert_file.empty() != tls_key_file.empty())
    return fail("give both --tls-cert and --tls-key, or neither");
  if (!tls_cert_file.empty()) {
    if (!ReadPem(tls_cert_file, "CERTIFICATE", &c.tls_cert_pem, &r.error) ||
        !ReadPem(tls_key_file, "PRIVATE KEY", &c.tls_key_pem, &r.error)) {
      r.outcome = FlagResult::Outcome::kError;
      return r;
    }
  }
  if (c.grpc_port != 0 && c.grpc_port == c.http_port)
    return fail("--grpc-port and --http-port must differ");
  return r;
}

}  // namespace youbot::server
