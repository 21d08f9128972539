#include "server/autonomy/slam/relation_metrics.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "server/autonomy/slam/carmen_log.h"

namespace youbot::autonomy::slam {
namespace {

void MeanStd(const std::vector<double>& v, double* mean, double* stddev, double* max) {
  *mean = *stddev = *max = 0.0;
  if (v.empty()) return;
  double sum = 0.0;
  for (const double x : v) {
    sum += x;
    *max = std::max(*max, x);
  }
  *mean = sum / v.size();
  double sq = 0.0;
  for (const double x : v) sq += (x - *mean) * (x - *mean);
  *stddev = std::sqrt(sq / v.size());
}

}  // namespace

std::vector<Relation> ParseRelations(std::istream& in, int* malformed_lines) {
  std::vector<Relation> out;
  std::string line;
  int malformed = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string t1, t2;
    double x, y, z, roll, pitch, yaw;
    if (!(fields >> t1)) continue;  // blank line
    if (t1.front() == '#') continue;
    if (!(fields >> t2 >> x >> y >> z >> roll >> pitch >> yaw)) {
      ++malformed;
      continue;
    }
    const auto s1 = ParseTimestampMicros(t1);
    const auto s2 = ParseTimestampMicros(t2);
    if (!s1 || !s2) {
      ++malformed;
      continue;
    }
    out.push_back({*s1, *s2, Rigid2d(x, y, yaw)});
  }
  if (malformed_lines != nullptr) *malformed_lines = malformed;
  return out;
}

std::optional<std::vector<Relation>> ReadRelations(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error != nullptr) *error = path + ": cannot open";
    return std::nullopt;
  }
  return ParseRelations(in);
}

RelationMetrics EvaluateRelations(const TimedTrajectory& trajectory, const std::vector<Relation>& relations) {
  RelationMetrics m;
  m.num_relations = static_cast<int>(relations.size());
  std::vector<double> translation, rotation;
  for (const Relation& r : relations) {
    const auto a = trajectory.find(r.t1_us);
    const auto b = trajectory.find(r.t2_us);
    if (a == trajectory.end() || b == trajectory.end()) continue;
    const Rigid2d estimated = a->second.inverse() * b->second;
    const Rigid2d error = r.relative.inverse() * estimated;
    translation.push_back(error.translation().norm());
    rotation.push_back(std::abs(RadToDeg(error.rotation())));
  }
  m.num_evaluated = static_cast<int>(translation.size());
  MeanStd(translation, &m.translation_mean, &m.translation_std, &m.translation_max);
  MeanStd(rotation, &m.rotation_mean_deg, &m.rotation_std_deg, &m.rotation_max_deg);
  return m;
}

}  // namespace youbot::autonomy::slam
