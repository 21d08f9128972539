#include "server/autonomy/slam/carmen_log.h"

#include <charconv>
#include <cstdio>
#include <memory>
#include <numbers>
#include <fstream>
#include <sstream>

namespace youbot::autonomy::slam {
namespace {

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

bool ParseDouble(std::string_view text, double* value) {
  // std::from_chars for double is available in GCC 11+.
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

struct PipeCloser {
  void operator()(FILE* f) const {
    if (f != nullptr) pclose(f);
  }
};

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

}  // namespace

std::optional<int64_t> ParseTimestampMicros(std::string_view text) {
  if (text.empty()) return std::nullopt;
  bool negative = false;
  if (text.front() == '-') {
    negative = true;
    text.remove_prefix(1);
  }
  const size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  std::string_view fraction = dot == std::string_view::npos ? std::string_view() : text.substr(dot + 1);
  if (whole.empty() || fraction.size() > 6) return std::nullopt;
  int64_t seconds = 0;
  for (const char c : whole) {
    if (c < '0' || c > '9') return std::nullopt;
    seconds = seconds * 10 + (c - '0');
  }
  int64_t micros = 0;
  for (size_t i = 0; i < 6; ++i) {
    int digit = 0;
    if (i < fraction.size()) {
      if (fraction[i] < '0' || fraction[i] > '9') return std::nullopt;
      digit = fraction[i] - '0';
    }
    micros = micros * 10 + digit;
  }
  const int64_t total = seconds * 1000000 + micros;
  return negative ? -total : total;
}

std::optional<CarmenLaserScan> ParseFlaserLine(std::string_view line) {
  const std::vector<std::string_view> t = Split(line);
  if (t.size() < 2 || t[0] != "FLASER") return std::nullopt;
  double count_value = 0.0;
  if (!ParseDouble(t[1], &count_value) || count_value < 0 || count_value > 100000) return std::nullopt;
  const size_t n = static_cast<size_t>(count_value);
  if (t.size() < 2 + n + 7) return std::nullopt;
  CarmenLaserScan scan;
  scan.ranges.resize(n);
  for (size_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (!ParseDouble(t[2 + i], &r)) return std::nullopt;
    scan.ranges[i] = static_cast<float>(r);
  }
  double v[6];
  for (int i = 0; i < 6; ++i) {
    if (!ParseDouble(t[2 + n + i], &v[i])) return std::nullopt;
  }
  scan.laser_pose = Rigid2d(v[0], v[1], v[2]);
  scan.odometry = Rigid2d(v[3], v[4], v[5]);
  const std::optional<int64_t> stamp = ParseTimestampMicros(t[2 + n + 6]);
  if (!stamp) return std::nullopt;
  scan.timestamp_us = *stamp;
  return scan;
}

std::optional<CarmenOdometry> ParseOdomLine(std::string_view line) {
  const std::vector<std::string_view> t = Split(line);
  if (t.size() < 8 || t[0] != "ODOM") return std::nullopt;
  double v[6];
  for (int i = 0; i < 6; ++i) {
    if (!ParseDouble(t[1 + i], &v[i])) return std::nullopt;
  }
  const std::optional<int64_t> stamp = ParseTimestampMicros(t[7]);
  if (!stamp) return std::nullopt;
  CarmenOdometry odom;
  odom.timestamp_us = *stamp;
  odom.pose = Rigid2d(v[0], v[1], v[2]);
  odom.translational_velocity = v[3];
  odom.rotational_velocity = v[4];
  return odom;
}

CarmenLog ParseCarmenLog(std::istream& in, size_t max_scans) {
  CarmenLog log;
  std::string line;
  while (std::getline(in, line)) {
    const std::string_view view(line);
    if (view.starts_with("FLASER")) {
      if (auto scan = ParseFlaserLine(view)) {
        log.scans.push_back(std::move(*scan));
        if (max_scans > 0 && log.scans.size() >= max_scans) break;
      } else {
        ++log.malformed_lines;
      }
    } else if (view.starts_with("ODOM")) {
      if (auto odom = ParseOdomLine(view)) log.odometry.push_back(*odom);
      else ++log.malformed_lines;
    }
  }
  return log;
}

std::optional<CarmenLog> ReadCarmenLog(const std::string& path, size_t max_scans, std::string* error) {
  if (FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    if (error != nullptr) *error = path + ": cannot open";
    return std::nullopt;
  }
  if (path.ends_with(".bz2")) {
    const std::string command = "bzcat " + ShellQuote(path) + " 2>/dev/null";
    std::unique_ptr<FILE, PipeCloser> pipe(popen(command.c_str(), "r"));
    if (!pipe) {
      if (error != nullptr) *error = "cannot run bzcat for " + path;
      return std::nullopt;
    }
    char buffer[1 << 16];
    size_t got = 0;
    // Read in chunks and parse line by line, stopping early when max_scans is reached.
    CarmenLog log;
    std::string pending;
    while ((got = std::fread(buffer, 1, sizeof(buffer), pipe.get())) > 0) {
      pending.append(buffer, got);
      size_t begin = 0;
      size_t end;
      while ((end = pending.find('\n', begin)) != std::string::npos) {
        const std::string_view line(pending.data() + begin, end - begin);
        if (line.starts_with("FLASER")) {
          if (auto scan = ParseFlaserLine(line)) log.scans.push_back(std::move(*scan));
          else ++log.malformed_lines;
        } else if (line.starts_with("ODOM")) {
          if (auto odom = ParseOdomLine(line)) log.odometry.push_back(*odom);
          else ++log.malformed_lines;
        }
        begin = end + 1;
        if (max_scans > 0 && log.scans.size() >= max_scans) return log;
      }
      pending.erase(0, begin);
    }
    if (log.scans.empty() && log.odometry.empty()) {
      if (error != nullptr) *error = path + ": no FLASER or ODOM lines (is bzcat installed?)";
      return std::nullopt;
    }
    return log;
  }
  std::ifstream in(path);
  return ParseCarmenLog(in, max_scans);
}

LidarScan ToLidarScan(const CarmenLaserScan& scan, double range_max) {
  LidarScan out;
  out.stamp = static_cast<double>(scan.timestamp_us) * 1e-6;
  const size_t n = scan.ranges.size();
  out.angle_min = -std::numbers::pi / 2.0;
  out.angle_increment = n > 0 ? std::numbers::pi / static_cast<double>(n) : 0.0;
  out.range_max = range_max;
  out.ranges = scan.ranges;
  return out;
}

}  // namespace youbot::autonomy::slam
