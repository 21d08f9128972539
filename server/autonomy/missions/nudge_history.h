// The nudges tried on a table, so that an object a nudge leaves out of reach is nudged at
// most a set number of times. A nudge counts for an object near where it was tried or
// near where it was planned to leave the object: a nudge that misses leaves the object
// where it was, one that works moves it to (about) the planned place. Each nudge has a
// kind (a caging nudge, a closed-gripper push, a cluster sweep), so that a kind that
// keeps failing on an object is not tried on it again and again.
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_NUDGE_HISTORY_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_NUDGE_HISTORY_H_

#include <algorithm>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy::missions {

enum class NudgeKind { kCage, kPush, kClusterSweep };

class NudgeHistory {
 public:
  // Records a nudge of `kind` tried on the object at `tried_at` (map frame), planned to
  // leave it at `expected` (none when no plan was reached).
  void Record(NudgeKind kind, const Eigen::Vector2d& tried_at, const std::optional<Eigen::Vector2d>& expected) {
    nudges_.push_back({kind, tried_at, expected});
  }

  // The nudges of any kind that count for an object at `position`: tried or expected
  // within `radius` (m).
  int CountNear(const Eigen::Vector2d& position, double radius) const { return Count(position, radius, std::nullopt); }

  // The same, of one kind only.
  int CountNear(const Eigen::Vector2d& position, double radius, NudgeKind kind) const {
    return Count(position, radius, kind);
  }

  // The nudges of `kind` tried on an object that is still within `radius` (m) of where
  // they were tried: the ones that did not move it.
  int CountFutile(const Eigen::Vector2d& position, double radius, NudgeKind kind) const {
    return static_cast<int>(std::count_if(nudges_.begin(), nudges_.end(), [&](const Nudge& n) {
      return n.kind == kind && (n.tried_at - position).norm() < radius;
    }));
  }

 private:
  struct Nudge {
    NudgeKind kind;
    Eigen::Vector2d tried_at;
    std::optional<Eigen::Vector2d> expected;
  };

  int Count(const Eigen::Vector2d& position, double radius, std::optional<NudgeKind> kind) const {
    return static_cast<int>(std::count_if(nudges_.begin(), nudges_.end(), [&](const Nudge& n) {
      if (kind && n.kind != *kind) return false;
      return (n.tried_at - position).norm() < radius || (n.expected && (*n.expected - position).norm() < radius);
    }));
  }

  std::vector<Nudge> nudges_;
};

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_NUDGE_HISTORY_H_
