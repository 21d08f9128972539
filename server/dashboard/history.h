// History: what the gateway remembers since the last Reset so a (re)connecting page can
// redraw its trajectory and plots (DashboardHistory). Fed on the io thread from the
// snapshots it forwards; every series is bounded (halved by decimation when full).
#ifndef YOUBOT_SERVER_DASHBOARD_HISTORY_H_
#define YOUBOT_SERVER_DASHBOARD_HISTORY_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "youbot/v1/dashboard.pb.h"
#include "youbot/v1/mission.pb.h"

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

// ActivityEvents: event-log entries (ServerEvent) the gateway derives from the snapshots
// it forwards, for what the sim does not announce itself. Fed on the io thread.
//   - "mission": a mission's state or phase changed (id, kind, state, phase; the error of
//     a FAILED one goes out as "error"). Phases that name a grasp step (grasp, pick, place,
//     release, lift) also go out as "grasp", so TransferObjects' grasps are logged.
//   - "replan": the planned path's end (the goal when valid) moved by more than
//     kGoalMove, or a point of the new path lies more than kPathTolerance off the previous
//     path (a new route to the same goal; following and trimming the path is no replan).
//   - "loop_closure" (localization NONE) or "pose_correction" (GPS modes): between two
//     states dt <= kMaxJumpDt of sim time apart, the estimate moved more than
//     kJump + kJumpRate * dt (or kYawJump + kYawJumpRate * dt) beyond what the measured
//     velocity explains (mid-point integration).
//     States further apart (the gateway forwards at most 25 per wall second, so at sim
//     speeds above about 10) are not compared.
// A new world (OnScene with another reset count) forgets all previous snapshots.
class ActivityEvents {
 public:
  static constexpr double kGoalMove = 0.10;       // m
  static constexpr double kPathTolerance = 0.15;  // m
  static constexpr double kJump = 0.10;           // m beyond odometry, plus kJumpRate * dt
  static constexpr double kYawJump = 0.10;        // rad beyond odometry, plus kYawJumpRate * dt
  // The mid-point prediction misses what the velocity did between two states (a turn
  // starting or ending, wheel slip): its error grows with the states' spacing.
  static constexpr double kJumpRate = 0.2;        // m/s
  static constexpr double kYawJumpRate = 0.5;     // rad/s
  static constexpr double kMaxJumpDt = 0.5;       // s of sim time

  void OnScene(const v1::SceneModel& scene);
  // sim_time: when the gateway saw it (a Mission carries no update time).
  std::vector<v1::ServerEvent> OnMission(const v1::Mission& mission, double sim_time);
  std::vector<v1::ServerEvent> OnState(const v1::RobotState& state);
  std::vector<v1::ServerEvent> OnMap(const v1::MapSnapshot& map);

 private:
  bool have_scene_ = false;
  uint64_t reset_count_ = 0;
  std::string mission_id_, mission_phase_;
  int mission_state_ = -1;
  std::optional<v1::RobotState> last_state_;
  std::vector<v1::Point2D> path_;
  bool have_path_ = false;
};

// The index of the robot's base body in `names` (e.g. "base", "youbot_base",
// "base_link"), or -1.
int FindBaseBody(const std::vector<std::string>& names);

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_HISTORY_H_
