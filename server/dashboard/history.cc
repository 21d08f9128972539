#include "server/dashboard/history.h"

#include <cmath>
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

}  // namespace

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
