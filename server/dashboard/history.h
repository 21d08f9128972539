// History: what the gateway remembers since the last Reset so a (re)connecting page can
// redraw its trajectory and plots (DashboardHistory). Fed on the io thread from the
// snapshots it forwards; every series is bounded (halved by decimation when full).
#ifndef YOUBOT_SERVER_DASHBOARD_HISTORY_H_
#define YOUBOT_SERVER_DASHBOARD_HISTORY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "youbot/v1/dashboard.pb.h"

namespace youbot::server::dashboard {

class History {
 public:
  static constexpr size_t kMaxSamples = 8192;  // per series
  static constexpr double kMinStep = 0.05;     // m between trajectory samples
  static constexpr double kMaxGap = 1.0;       // s of sim time: a sample at least this often

  // A new world: forget everything (a reset count that did not change keeps it all).
  void OnScene(const v1::SceneModel& scene);
  void OnState(const v1::RobotState& state);
  void OnPoses(const v1::BodyPoses& poses);
  void OnMap(const v1::MapSnapshot& map, double free_area);

  uint64_t reset_count() const { return reset_count_; }
  int base_body() const { return base_body_; }
  // The message without missions (the caller adds them).
  v1::DashboardHistory ToProto() const;

 private:
  struct Series {
    explicit Series(int s) : stride(s) {}
    int stride;
    std::vector<float> values;
    void Add(std::initializer_list<float> sample);
  };
  uint64_t reset_count_ = 0;
  bool have_scene_ = false;
  int base_body_ = -1;
  Series trajectory_{3}, truth_{3}, coverage_{2}, tick_{2};
};

// The index of the robot's base body in `names` (e.g. "base", "youbot_base",
// "base_link"), or -1.
int FindBaseBody(const std::vector<std::string>& names);

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_HISTORY_H_
