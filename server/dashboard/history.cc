#include "server/dashboard/history.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <regex>

namespace youbot::server::dashboard {
namespace {

// Appends when the pose moved kMinStep or kMaxGap passed since the last sample.
bool Due(const std::vector<float>& v, float t, float x, float y) {
  if (v.size() < 3) return true;
  const float* last = v.data() + v.size() - 3;
  if (t < last[0]) return true;  // time went back: keep the sample
  return std::hypot(x - last[1], y - last[2]) >= History::kMinStep || t - last[0] >= History::kMaxGap;
}

v1::ServerEvent MakeEvent(double t, const std::string& kind, std::string text) {
  v1::ServerEvent ev;
  ev.set_sim_time(t);
  ev.set_kind(kind);
  ev.set_text(std::move(text));
  return ev;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

double WrapAngle(double a) { return std::remainder(a, 2 * M_PI); }

// Distance from p to the polyline (or to its single point).
double DistanceToPath(const v1::Point2D& p, const std::vector<v1::Point2D>& path) {
  double best = INFINITY;
  for (size_t i = 0; i < path.size(); ++i) {
    const v1::Point2D& a = path[i];
    const v1::Point2D& b = i + 1 < path.size() ? path[i + 1] : path[i];
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    const double len2 = dx * dx + dy * dy;
    double u = len2 > 0 ? ((p.x() - a.x()) * dx + (p.y() - a.y()) * dy) / len2 : 0;
    u = std::clamp(u, 0.0, 1.0);
    best = std::min(best, std::hypot(p.x() - (a.x() + u * dx), p.y() - (a.y() + u * dy)));
  }
  return best;
}

std::string Xy(double x, double y) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", x, y);
  return buf;
}

}  // namespace

void ActivityEvents::OnScene(const v1::SceneModel& scene) {
  if (have_scene_ && scene.reset_count() == reset_count_) return;
  have_scene_ = true;
  reset_count_ = scene.reset_count();
  last_state_.reset();
  path_.clear();
  have_path_ = false;
}

std::vector<v1::ServerEvent> ActivityEvents::OnMission(const v1::Mission& m, double t) {
  std::vector<v1::ServerEvent> out;
  const bool same = m.id() == mission_id_;
  const bool state_changed = !same || m.state() != mission_state_;
  const bool phase_changed = !same || m.phase() != mission_phase_;
  if (!state_changed && !phase_changed) return out;
  mission_id_ = m.id();
  mission_state_ = m.state();
  mission_phase_ = m.phase();
  std::string text = m.id() + " " + v1::MissionKind_Name(m.kind()) + " " + v1::MissionState_Name(m.state());
  if (!m.phase().empty()) text += " phase=" + m.phase();
  if (!m.progress().detail().empty()) text += " (" + m.progress().detail() + ")";
  out.push_back(MakeEvent(t, "mission", text));
  if (state_changed && m.state() == v1::FAILED)
    out.push_back(MakeEvent(t, "error", m.id() + " failed: " + m.error()));
  if (phase_changed && m.state() == v1::RUNNING) {
    static const std::regex kGrasp("grasp|pick|place|release|lift", std::regex::icase);
    if (std::regex_search(m.phase(), kGrasp))
      out.push_back(MakeEvent(t, "grasp", m.id() + " " + Lower(m.phase()) +
                                              (m.progress().detail().empty() ? "" : " (" + m.progress().detail() + ")")));
  }
  return out;
}

std::vector<v1::ServerEvent> ActivityEvents::OnState(const v1::RobotState& s) {
  std::vector<v1::ServerEvent> out;
  if (last_state_) {
    const v1::RobotState& a = *last_state_;
    const double dt = s.sim_time() - a.sim_time();
    if (dt > 0 && dt <= kMaxJumpDt && a.localization_mode() == s.localization_mode()) {
      // Odometry's prediction: the measured body velocity at the mid-point heading.
      const double vf = 0.5 * (a.measured_velocity().forward() + s.measured_velocity().forward());
      const double vl = 0.5 * (a.measured_velocity().lateral() + s.measured_velocity().lateral());
      const double w = 0.5 * (a.measured_velocity().yaw_rate() + s.measured_velocity().yaw_rate());
      const double yaw_mid = a.estimated_pose().yaw() + 0.5 * w * dt;
      const double px = a.estimated_pose().x() + (std::cos(yaw_mid) * vf - std::sin(yaw_mid) * vl) * dt;
      const double py = a.estimated_pose().y() + (std::sin(yaw_mid) * vf + std::cos(yaw_mid) * vl) * dt;
      const double jump = std::hypot(s.estimated_pose().x() - px, s.estimated_pose().y() - py);
      const double yaw_jump = std::abs(WrapAngle(s.estimated_pose().yaw() - a.estimated_pose().yaw() - w * dt));
      if (jump > kJump + kJumpRate * dt || yaw_jump > kYawJump + kYawJumpRate * dt) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "the estimate moved %.2f m and %.2f rad beyond odometry, to %s",
                      jump, yaw_jump, Xy(s.estimated_pose().x(), s.estimated_pose().y()).c_str());
        out.push_back(MakeEvent(s.sim_time(),
                                s.localization_mode() == v1::NONE ? "loop_closure" : "pose_correction", buf));
      }
    }
  }
  last_state_ = s;
  return out;
}

std::vector<v1::ServerEvent> ActivityEvents::OnMap(const v1::MapSnapshot& map) {
  std::vector<v1::ServerEvent> out;
  std::vector<v1::Point2D> path(map.path().begin(), map.path().end());
  if (!path.empty() && map.goal_valid()) path.push_back(map.goal());
  if (have_path_ && !path.empty()) {
    bool replan = path_.empty();
    if (!replan) {
      const v1::Point2D& e0 = path_.back();
      const v1::Point2D& e1 = path.back();
      replan = std::hypot(e1.x() - e0.x(), e1.y() - e0.y()) > kGoalMove;
      for (size_t i = 0; !replan && i < path.size(); ++i)
        replan = DistanceToPath(path[i], path_) > kPathTolerance;
    }
    if (replan)
      out.push_back(MakeEvent(map.sim_time(), "replan",
                              "new path of " + std::to_string(map.path_size()) + " points to " +
                                  Xy(path.back().x(), path.back().y())));
  }
  have_path_ = true;
  path_ = std::move(path);
  return out;
}

int FindBaseBody(const std::vector<std::string>& names) {
  // Most specific first, as the page does (web/js/store.js).
  static const std::regex kPatterns[] = {
      std::regex("^(youbot[_./-]?)?base(_link)?$", std::regex::icase),
      std::regex("base_link", std::regex::icase),
      std::regex("(^|[_./-])base($|[_./-])", std::regex::icase),
      std::regex("base", std::regex::icase)};
  for (const auto& re : kPatterns)
    for (size_t i = 1; i < names.size(); ++i)
      if (std::regex_search(names[i], re)) return static_cast<int>(i);
  return -1;
}

void History::Series::Add(std::initializer_list<float> sample) {
  if (values.size() + sample.size() > kMaxSamples * static_cast<size_t>(stride)) {
    // Keep every other sample: the series still spans the whole time since the Reset.
    std::vector<float> kept;
    kept.reserve(values.size() / 2 + stride);
    const size_t n = values.size() / stride;
    for (size_t i = 0; i < n; i += 2)
      kept.insert(kept.end(), values.begin() + static_cast<long>(i * stride),
                  values.begin() + static_cast<long>((i + 1) * stride));
    values = std::move(kept);
  }
  values.insert(values.end(), sample.begin(), sample.end());
}

void History::OnScene(const v1::SceneModel& scene) {
  const std::vector<std::string> names(scene.body_names().begin(), scene.body_names().end());
  base_body_ = FindBaseBody(names);
  if (have_scene_ && scene.reset_count() == reset_count_) return;
  have_scene_ = true;
  reset_count_ = scene.reset_count();
  trajectory_.values.clear();
  truth_.values.clear();
  coverage_.values.clear();
  tick_.values.clear();
}

void History::OnState(const v1::RobotState& state) {
  const float t = static_cast<float>(state.sim_time());
  const float x = static_cast<float>(state.estimated_pose().x());
  const float y = static_cast<float>(state.estimated_pose().y());
  if (Due(trajectory_.values, t, x, y)) trajectory_.Add({t, x, y});
  if (tick_.values.empty() || tick_.values[tick_.values.size() - 2] != t)
    tick_.Add({t, static_cast<float>(state.autonomy_tick_ms())});
}

void History::OnPoses(const v1::BodyPoses& poses) {
  if (base_body_ < 0 || poses.positions_size() < 3 * (base_body_ + 1)) return;
  const float t = static_cast<float>(poses.sim_time());
  const float x = poses.positions(3 * base_body_);
  const float y = poses.positions(3 * base_body_ + 1);
  if (Due(truth_.values, t, x, y)) truth_.Add({t, x, y});
}

void History::OnMap(const v1::MapSnapshot& map, double free_area) {
  coverage_.Add({static_cast<float>(map.sim_time()), static_cast<float>(free_area)});
}

v1::DashboardHistory History::ToProto() const {
  v1::DashboardHistory h;
  h.set_reset_count(reset_count_);
  h.mutable_trajectory()->Add(trajectory_.values.begin(), trajectory_.values.end());
  h.mutable_truth_trajectory()->Add(truth_.values.begin(), truth_.values.end());
  h.mutable_coverage()->Add(coverage_.values.begin(), coverage_.values.end());
  h.mutable_tick_ms()->Add(tick_.values.begin(), tick_.values.end());
  return h;
}

}  // namespace youbot::server::dashboard
