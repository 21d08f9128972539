// Control with kinematic bases and synthetic scans: the velocity limits (speed,
// acceleration, mecanum wheel speed), the path follower (limits respected, slowing for
// turns and near obstacles, sideways travel, never into the lidar's blind sector) and the
// safety layer (it stops the base before contact whatever it is told, remembers what the
// lidar no longer sees, forgets what is gone, never adds motion).
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "server/autonomy/control/holonomic_path_follower.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/control/velocity_limits.h"
#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::control {
namespace {

using localization::Compose;
using localization::ExpTwist;
using localization::NormalizeAngle;
using localization::TransformPoint;

constexpr double kDt = 0.05;

double Speed(const BaseVelocity& v) { return std::hypot(v.forward, v.lateral); }

// ---- Velocity limits --------------------------------------------------------------------

TEST(VelocityLimits, SpeedAccelerationAndWheelSpeed) {
  const VelocityLimits limits;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  BaseVelocity previous;
  for (int i = 0; i < 2000; ++i) {
    const BaseVelocity desired{u(rng), u(rng), 2.0 * u(rng)};
    const BaseVelocity out = LimitVelocity(desired, previous, kDt, limits);
    EXPECT_LE(Speed(out), limits.max_speed + 1e-9);
    EXPECT_LE(std::abs(out.yaw_rate), limits.max_yaw_rate + 1e-9);
    EXPECT_LE(std::hypot(out.forward - previous.forward, out.lateral - previous.lateral),
              limits.max_acceleration * kDt + 1e-9);
    EXPECT_LE(std::abs(out.yaw_rate - previous.yaw_rate), limits.max_yaw_acceleration * kDt + 1e-9);
    EXPECT_LE(std::abs(out.forward) + std::abs(out.lateral) + limits.wheel_lever * std::abs(out.yaw_rate),
              limits.max_wheel_speed + 1e-9);
    previous = out;
  }
}

// Braking into a turn at full speed: the wheel rims bind, and the translation still
// slows at no more than max_acceleration while the turn takes the rim it frees.
TEST(VelocityLimits, TurningAtTheWheelRimLimitKeepsTheAcceleration) {
  const VelocityLimits limits;
  BaseVelocity previous{0.8, 0.0, 0.0};
  double first_full_turn = -1.0;
  for (int i = 0; i < 40; ++i) {
    const BaseVelocity out = LimitVelocity({0.25, 0.0, 1.5}, previous, kDt, limits);
    EXPECT_LE(std::hypot(out.forward - previous.forward, out.lateral - previous.lateral),
              limits.max_acceleration * kDt + 1e-9)
        << "tick " << i;
    EXPECT_LE(std::abs(out.yaw_rate - previous.yaw_rate), limits.max_yaw_acceleration * kDt + 1e-9);
    EXPECT_LE(std::abs(out.forward) + std::abs(out.lateral) + limits.wheel_lever * std::abs(out.yaw_rate),
              limits.max_wheel_speed + 1e-9);
    EXPECT_GE(out.yaw_rate, previous.yaw_rate - 1e-12) << "the turn never backs off";
    if (first_full_turn < 0 && out.yaw_rate > 0.95 * 1.45) first_full_turn = i * kDt;
    previous = out;
  }
  // The wanted command (0.25, 0, 1.5) scaled onto the rim is (0.242, 0, 1.45). The
  // translation needs 0.56 s to slow to it at 1 m/s^2; the turn follows it.
  EXPECT_NEAR(previous.forward, 0.8 * 0.25 / (0.25 + 0.385 * 1.5), 1e-3);
  EXPECT_NEAR(previous.yaw_rate, 0.8 * 1.5 / (0.25 + 0.385 * 1.5), 1e-3);
  EXPECT_GT(first_full_turn, 0.0);
  EXPECT_LT(first_full_turn, 0.7);
}

TEST(VelocityLimits, WheelSpeedDiamond) {
  const VelocityLimits limits;
  // The wheel-speed diamond: 0.8 m/s along an axis, 0.57 m/s diagonally, direction kept.
  const BaseVelocity diagonal = LimitWheelSpeed({1.0, 1.0, 0.0}, limits);
  EXPECT_NEAR(diagonal.forward, 0.4, 1e-9);
  EXPECT_NEAR(diagonal.lateral, 0.4, 1e-9);
  const BaseVelocity straight = LimitWheelSpeed({0.8, 0.0, 0.0}, limits);
  EXPECT_NEAR(straight.forward, 0.8, 1e-9);
  const BaseVelocity turning = LimitWheelSpeed({0.8, 0.0, 1.0}, limits);
  EXPECT_NEAR(turning.yaw_rate / turning.forward, 1.0 / 0.8, 1e-9);
}

// ---- Path follower ----------------------------------------------------------------------

struct FollowResult {
  bool reached = false;
  double time = 0.0;
  double max_speed = 0.0;
  double max_acceleration = 0.0;  // |dv| / dt between commands
  double max_yaw_rate = 0.0;      // |wz|
  double max_wheel_speed = 0.0;   // |vx| + |vy| + (lx + ly) |wz|, the mecanum rim speed
  double max_yaw_change = 0.0;    // |yaw - initial yaw|
  double max_travel_bearing = 0.0;  // of motion faster than 5 cm/s, from the forward axis
  std::vector<double> speeds;
  std::vector<Eigen::Vector3d> poses;
  std::vector<FollowerState> states;
};

// Follows `path` with a perfect kinematic base from `pose`.
FollowResult Follow(HolonomicPathFollower* follower, const std::vector<Eigen::Vector2d>& path, Eigen::Vector3d pose,
                    double clearance = 10.0, double time_limit = 60.0,
                    std::optional<Eigen::Vector2d> look_at = std::nullopt) {
  FollowResult r;
  follower->SetPath(path, look_at);
  BaseVelocity previous;
  const double yaw0 = pose.z();
  for (double t = 0.0; t < time_limit; t += kDt) {
    const BaseVelocity v = follower->Compute(pose, previous, clearance, kDt);
    r.states.push_back(follower->state());
    if (follower->state().goal_reached && Speed(v) < 1e-3 && std::abs(v.yaw_rate) < 1e-3) {
      r.reached = true;
      r.time = t;
      break;
    }
    r.max_speed = std::max(r.max_speed, Speed(v));
    r.max_yaw_rate = std::max(r.max_yaw_rate, std::abs(v.yaw_rate));
    r.max_wheel_speed = std::max(r.max_wheel_speed, std::abs(v.forward) + std::abs(v.lateral) +
                                                        follower->options().limits.wheel_lever * std::abs(v.yaw_rate));
    r.max_acceleration =
        std::max(r.max_acceleration, std::hypot(v.forward - previous.forward, v.lateral - previous.lateral) / kDt);
    if (Speed(v) > 0.05) {
      r.max_travel_bearing = std::max(r.max_travel_bearing, std::abs(std::atan2(v.lateral, v.forward)));
    }
    r.speeds.push_back(Speed(v));
    pose = Compose(pose, ExpTwist(Eigen::Vector3d(v.forward, v.lateral, v.yaw_rate) * kDt));
    r.poses.push_back(pose);
    r.max_yaw_change = std::max(r.max_yaw_change, std::abs(NormalizeAngle(pose.z() - yaw0)));
    previous = v;
  }
  return r;
}

TEST(PathFollower, RespectsSpeedAndAccelerationLimitsAndStopsAtTheGoal) {
  HolonomicPathFollower follower;
  const auto& o = follower.options();
  const FollowResult r = Follow(&follower, {{0, 0}, {5, 0}}, {0, 0, 0});
  ASSERT_TRUE(r.reached);
  EXPECT_LE(r.max_speed, o.limits.max_speed + 1e-9);
  EXPECT_GT(r.max_speed, 0.95 * o.limits.max_speed) << "a long straight is driven at top speed";
  EXPECT_LE(r.max_acceleration, o.limits.max_acceleration + 1e-6);
  const Eigen::Vector3d end = r.poses.back();
  EXPECT_LT((end.head<2>() - Eigen::Vector2d(5, 0)).norm(), o.goal_tolerance + 0.02);
  // 5 m at 0.8 m/s with 1 m/s^2 up and 0.8 m/s^2 down: a little over 7 s.
  EXPECT_LT(r.time, 8.5);
  // It brakes before the goal: the speed falls over the last half metre.
  const size_t n = r.speeds.size();
  ASSERT_GT(n, 20u);
  EXPECT_LT(r.speeds[n - 1], 0.2);
}

TEST(PathFollower, WaypointsArePassedAtEndSpeed) {
  PathFollowerOptions options;
  options.end_speed = 0.3;
  options.goal_tolerance = 0.2;
  HolonomicPathFollower follower(options);
  follower.SetPath({{0, 0}, {3, 0}});
  BaseVelocity previous;
  Eigen::Vector3d pose(0, 0, 0);
  double speed_at_goal = 0.0;
  for (int i = 0; i < 400 && !follower.state().goal_reached; ++i) {
    previous = follower.Compute(pose, previous, 10.0, kDt);
    speed_at_goal = Speed(previous);
    pose = Compose(pose, ExpTwist(Eigen::Vector3d(previous.forward, previous.lateral, previous.yaw_rate) * kDt));
  }
  EXPECT_TRUE(follower.state().goal_reached);
  EXPECT_GT(speed_at_goal, 0.25) << "a waypoint does not need a stop";
}

TEST(PathFollower, SlowsDownForTurns) {
  HolonomicPathFollower follower;
  const auto& o = follower.options();
  // 4 m east, then a right-angle turn north for 4 m.
  const FollowResult r = Follow(&follower, {{0, 0}, {4, 0}, {4, 4}}, {0, 0, 0});
  ASSERT_TRUE(r.reached);
  double at_corner = 1e9, before = 0.0;
  for (size_t i = 0; i < r.poses.size(); ++i) {
    const double to_corner = (r.poses[i].head<2>() - Eigen::Vector2d(4, 0)).norm();
    if (to_corner < 0.4) at_corner = std::min(at_corner, r.speeds[i]);
    if (r.poses[i].x() > 1.0 && r.poses[i].x() < 2.0 && std::abs(r.poses[i].y()) < 0.05) {
      before = std::max(before, r.speeds[i]);
    }
  }
  EXPECT_GT(before, 0.95 * o.limits.max_speed);
  EXPECT_LT(at_corner, o.min_turn_speed + 0.15) << "slows to about min_turn_speed at a right angle";
  // Through the corner (it turns) speed, acceleration, yaw rate and wheel rims stay
  // within their limits.
  EXPECT_LE(r.max_speed, o.limits.max_speed + 1e-9);
  EXPECT_LE(r.max_acceleration, o.limits.max_acceleration + 1e-6);
  EXPECT_LE(r.max_yaw_rate, o.limits.max_yaw_rate + 1e-9);
  EXPECT_LE(r.max_wheel_speed, o.limits.max_wheel_speed + 1e-6);
  // The corner limit is announced ahead of the corner.
  bool announced = false;
  for (size_t i = 0; i < r.poses.size(); ++i) {
    if (r.poses[i].x() > 3.4 && r.poses[i].x() < 3.9 && r.states[i].corner_speed < o.limits.max_speed - 0.1) {
      announced = true;
    }
  }
  EXPECT_TRUE(announced);
  // A gentle bend (20 deg) costs little speed.
  HolonomicPathFollower gentle_follower;
  const FollowResult gentle = Follow(&gentle_follower, {{0, 0}, {4, 0}, {8, 4 * std::tan(0.35)}}, {0, 0, 0});
  double gentle_min = 1e9;
  for (size_t i = 0; i < gentle.poses.size(); ++i) {
    if ((gentle.poses[i].head<2>() - Eigen::Vector2d(4, 0)).norm() < 0.4) gentle_min = std::min(gentle_min, gentle.speeds[i]);
  }
  EXPECT_GT(gentle_min, 0.55);
}

TEST(PathFollower, SlowsDownNearObstacles) {
  const auto& o = PathFollowerOptions{};
  double previous_max = 0.0;
  for (double clearance : {o.stop_clearance, 0.4, 0.5, 1.0}) {
    HolonomicPathFollower follower;
    const FollowResult r = Follow(&follower, {{0, 0}, {6, 0}}, {0, 0, 0}, clearance);
    ASSERT_TRUE(r.reached) << clearance;
    EXPECT_GE(r.max_speed, previous_max) << "more room, more speed";
    if (clearance <= o.stop_clearance) {
      EXPECT_LE(r.max_speed, o.min_clearance_speed + 1e-9);
    }
    if (clearance >= o.slow_clearance) {
      EXPECT_GT(r.max_speed, 0.95 * o.limits.max_speed);
    }
    previous_max = r.max_speed;
  }
}

TEST(PathFollower, DrivesSidewaysRatherThanTurningAndNeverIntoTheBlindSector) {
  // Facing north, the way goes east: sideways (the right side first) needs no turn.
  HolonomicPathFollower follower;
  const FollowResult sideways = Follow(&follower, {{0, 0}, {4, 0}}, {0, 0, std::numbers::pi / 2});
  ASSERT_TRUE(sideways.reached);
  EXPECT_LT(sideways.max_yaw_change, 0.2);
  EXPECT_EQ(sideways.states[20].travel_axis, -1);
  // Without sideways travel it turns to face the way.
  PathFollowerOptions forward_only;
  forward_only.sideways = false;
  HolonomicPathFollower forward_follower(forward_only);
  const FollowResult turned = Follow(&forward_follower, {{0, 0}, {4, 0}}, {0, 0, std::numbers::pi / 2});
  ASSERT_TRUE(turned.reached);
  EXPECT_GT(turned.max_yaw_change, 1.2);
  // Sideways is faster here: no time lost turning.
  EXPECT_LT(sideways.time, turned.time);
  // The way lies behind: the base turns before it moves that way, never backing blind.
  HolonomicPathFollower behind_follower;
  const FollowResult behind = Follow(&behind_follower, {{0, 0}, {-4, 0}}, {0, 0, 0});
  ASSERT_TRUE(behind.reached);
  EXPECT_LE(behind.max_travel_bearing, behind_follower.options().blind_bearing + 1e-6);
}

TEST(PathFollower, TurnsWhenTheLastStretchLiesInTheBlindSector) {
  // A path shorter than face_travel_distance whose end lies behind the base (a transfer
  // leg's last 0.45 m to a staging pose): the base used to keep its yaw there, and the
  // blind-sector limit held it still for good. It must turn and arrive.
  HolonomicPathFollower follower;
  ASSERT_LT(0.45, follower.options().face_travel_distance);
  const FollowResult r = Follow(&follower, {{0, 0}, {-0.45, 0.05}}, {0, 0, 0.2});
  ASSERT_TRUE(r.reached);
  EXPECT_LE(r.max_travel_bearing, follower.options().blind_bearing + 1e-6);
  EXPECT_NEAR(r.poses.back().x(), -0.45, follower.options().goal_tolerance);
  // Also with a target to look at that lies the other way.
  HolonomicPathFollower looking;
  const FollowResult l = Follow(&looking, {{0, 0}, {-0.45, 0.0}}, {0, 0, 0}, 10.0, 60.0, Eigen::Vector2d(3, 0));
  ASSERT_TRUE(l.reached);
  EXPECT_LE(l.max_travel_bearing, looking.options().blind_bearing + 1e-6);
}

TEST(PathFollower, TurnsToLookAtTheTargetAtTheEnd) {
  HolonomicPathFollower follower;
  // Arrive facing east; the target lies to the west, behind the base.
  const FollowResult r = Follow(&follower, {{0, 0}, {2, 0}}, {0, 0, 0}, 10.0, 60.0, Eigen::Vector2d(-3, 0.5));
  ASSERT_TRUE(r.reached);
  const Eigen::Vector3d end = r.poses.back();
  const double bearing = std::atan2(0.5 - end.y(), -3 - end.x());
  // Good enough when the target is inside look_tolerance of straight ahead.
  EXPECT_LE(std::abs(NormalizeAngle(bearing - end.z())), follower.options().look_tolerance + 0.1);
  // Turn(): a yaw rate toward the heading, no translation, within the limits.
  BaseVelocity v;
  for (int i = 0; i < 10; ++i) v = follower.Turn({0, 0, 0}, 2.0, v, 10.0, kDt);
  EXPECT_EQ(v.forward, 0.0);
  EXPECT_EQ(v.lateral, 0.0);
  EXPECT_GT(v.yaw_rate, 0.5);
  EXPECT_LE(v.yaw_rate, follower.options().limits.max_yaw_rate + 1e-9);
  // Near an obstacle it turns slowly.
  BaseVelocity slow;
  for (int i = 0; i < 20; ++i) slow = follower.Turn({0, 0, 0}, 2.0, slow, follower.options().stop_clearance, kDt);
  EXPECT_LE(slow.yaw_rate, follower.options().min_turn_rate + 1e-9);
}

// ---- Safety layer -----------------------------------------------------------------------

// Axis-aligned boxes as obstacles, and a Hokuyo-like scan of them.
struct Box {
  Eigen::Vector2d min, max;
};

double RayBox(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Box& b) {
  double lo = 0.0, hi = 1e9;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return 1e9;
      continue;
    }
    double t1 = (b.min[a] - o[a]) / d[a], t2 = (b.max[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
  }
  return lo <= hi ? lo : 1e9;
}

LidarScan Scan(const Eigen::Vector3d& pose, const std::vector<Box>& boxes) {
  LidarScan scan;
  scan.angle_min = -2.0944;
  scan.angle_increment = 4.18879 / 683;
  scan.range_max = 5.0;
  scan.mount = Eigen::Vector3d(0.25, 0.0, 0.0);
  const Eigen::Vector2d origin = TransformPoint(pose, scan.mount.head<2>());
  scan.ranges.resize(684);
  for (int i = 0; i < 684; ++i) {
    const double a = pose.z() + scan.angle_min + i * scan.angle_increment;
    double r = 5.0;
    for (const auto& b : boxes) r = std::min(r, RayBox(origin, {std::cos(a), std::sin(a)}, b));
    scan.ranges[i] = static_cast<float>(std::min(r, 5.0));
  }
  return scan;
}

// The footprint's distance to the boxes (negative when overlapping), from its outline.
double Clearance(const Eigen::Vector3d& pose, const std::vector<Box>& boxes, const SafetyOptions& o) {
  double best = 1e9;
  for (int k = 0; k <= 40; ++k) {
    const double t = -1.0 + 2.0 * k / 40;
    for (const Eigen::Vector2d& local : {Eigen::Vector2d(o.half_length, t * o.half_width),
                                        Eigen::Vector2d(-o.half_length, t * o.half_width),
                                        Eigen::Vector2d(t * o.half_length, o.half_width),
                                        Eigen::Vector2d(t * o.half_length, -o.half_width)}) {
      const Eigen::Vector2d p = TransformPoint(pose, local);
      for (const auto& b : boxes) {
        const Eigen::Vector2d q = (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0);
        const bool inside = (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
        best = std::min(best, inside ? -0.01 : q.norm());
      }
    }
  }
  return best;
}

// A base that carries out commands 0.1 s late and within 1.2 m/s^2, as the safety layer
// assumes, told to keep driving `command` (base frame) regardless.
struct Drive {
  Eigen::Vector3d pose;
  double min_clearance = 1e9;
  double final_speed = 0.0;
};

Drive DriveInto(Eigen::Vector3d pose, const BaseVelocity& command, const std::vector<Box>& boxes,
                double duration = 6.0, SafetyLayer* shared = nullptr, bool scan = true) {
  SafetyLayer own;
  SafetyLayer& safety = shared ? *shared : own;
  const SafetyOptions& o = safety.options();
  std::vector<BaseVelocity> pipeline(2);  // latency: two ticks of 50 ms
  BaseVelocity actual;
  Drive d;
  for (double t = 0.0; t < duration; t += kDt) {
    if (scan) safety.AddScan(Scan(pose, boxes), pose, t);
    pipeline.push_back(safety.Limit(command, pose));
    const BaseVelocity target = pipeline.front();
    pipeline.erase(pipeline.begin());
    // The base tracks the delayed command within its deceleration.
    const Eigen::Vector2d dv(target.forward - actual.forward, target.lateral - actual.lateral);
    const double max_dv = o.max_deceleration * kDt;
    const Eigen::Vector2d step = dv.norm() > max_dv ? Eigen::Vector2d(dv * (max_dv / dv.norm())) : dv;
    actual.forward += step.x();
    actual.lateral += step.y();
    actual.yaw_rate = target.yaw_rate;
    pose = Compose(pose, ExpTwist(Eigen::Vector3d(actual.forward, actual.lateral, actual.yaw_rate) * kDt));
    d.min_clearance = std::min(d.min_clearance, Clearance(pose, boxes, o));
  }
  d.pose = pose;
  d.final_speed = Speed(actual);
  return d;
}

TEST(SafetyLayer, StopsBeforeContactWhateverItIsTold) {
  const SafetyOptions o;
  // A wall across the way 1.5 m ahead of the front face, and to the right.
  const std::vector<Box> wall{{{1.5 + o.half_length, -3.0}, {1.7 + o.half_length, 3.0}}};
  const Drive ahead = DriveInto({0, 0, 0}, {0.8, 0.0, 0.0}, wall);
  EXPECT_GT(ahead.min_clearance, 0.0) << "no contact";
  EXPECT_GT(ahead.min_clearance, o.stop_margin - 0.015);
  EXPECT_LT(ahead.min_clearance, o.stop_margin + 0.1) << "and not absurdly early";
  EXPECT_LT(ahead.final_speed, 0.01);
  const std::vector<Box> side{{{-3.0, -1.5 - o.half_width - 0.2}, {3.0, -1.5 - o.half_width}}};
  const Drive sideways = DriveInto({0, 0, 0}, {0.0, -0.8, 0.0}, side);
  EXPECT_GT(sideways.min_clearance, 0.0);
  EXPECT_LT(sideways.final_speed, 0.01);
  // Diagonally into a corner.
  const std::vector<Box> corner{{{1.0, -3.0}, {1.2, 3.0}}, {{-3.0, 1.0}, {3.0, 1.2}}};
  const Drive diagonal = DriveInto({0, 0, 0.3}, {0.5, 0.5, 0.0}, corner);
  EXPECT_GT(diagonal.min_clearance, 0.0);
}

TEST(SafetyLayer, LetsTheBasePassAlongAWallButNotTurnIntoIt) {
  const SafetyOptions o;
  // A wall along the way, 5 cm beside the right side: driving on is fine.
  const std::vector<Box> wall{{{-3.0, -o.half_width - 0.05 - 0.2}, {6.0, -o.half_width - 0.05}}};
  SafetyLayer safety;
  const Eigen::Vector3d pose(0, 0, 0);
  // The base came along the wall, so it saw the part now beside its rear (blind there).
  for (int i = 0; i <= 20; ++i) {
    const Eigen::Vector3d earlier(-1.0 + i * 0.05, 0, 0);
    safety.AddScan(Scan(earlier, wall), earlier, i * kDt);
  }
  const BaseVelocity along = safety.Limit({0.8, 0.0, 0.0}, pose);
  EXPECT_NEAR(along.forward, 0.8, 1e-9);
  EXPECT_FALSE(safety.report().limited);
  // Turning there would swing a corner into the wall: the yaw rate is dropped.
  const BaseVelocity turn = safety.Limit({0.0, 0.0, 1.0}, pose);
  EXPECT_EQ(turn.yaw_rate, 0.0);
  EXPECT_TRUE(safety.report().turn_blocked);
  // With room, turning is fine.
  const std::vector<Box> far{{{-3.0, -1.5}, {6.0, -1.3}}};
  SafetyLayer roomy;
  roomy.AddScan(Scan(pose, far), pose, 0.0);
  EXPECT_NEAR(roomy.Limit({0.0, 0.0, 1.0}, pose).yaw_rate, 1.0, 1e-9);
  // A turn under way is checked as swept: drive on with a turn toward the wall, no contact.
  const Drive d = DriveInto({0, 0, 0}, {0.5, 0.0, -0.8}, wall, 4.0);
  EXPECT_GT(d.min_clearance, 0.0);
}

TEST(SafetyLayer, RemembersWhatTheLidarNoLongerSeesAndForgetsWhatIsGone) {
  const SafetyOptions o;
  // A wall 0.6 m behind the base: seen while facing it, then the base turns away.
  const std::vector<Box> wall{{{-0.6 - o.half_length - 0.2, -3.0}, {-0.6 - o.half_length, 3.0}}};
  SafetyLayer safety;
  safety.AddScan(Scan({0, 0, std::numbers::pi}, wall), {0, 0, 0}, 0.0);  // seen facing west... from a base pose
  // (the scan was taken facing the wall; the base now faces east, the wall in the blind sector)
  SafetyLayer memory;
  memory.AddScan(Scan({0, 0, std::numbers::pi}, wall), {0, 0, std::numbers::pi}, 0.0);
  const Eigen::Vector3d facing_away(0, 0, 0);
  for (int i = 1; i <= 20; ++i) memory.AddScan(Scan(facing_away, wall), facing_away, i * kDt);
  EXPECT_GT(memory.memory_size(), 50u);
  // Backing up toward it stops before contact, from memory alone.
  const Drive back = DriveInto(facing_away, {-0.5, 0.0, 0.0}, wall, 4.0, &memory);
  EXPECT_GT(back.min_clearance, 0.0);
  EXPECT_LT(back.final_speed, 0.01);
  // An obstacle that moves away: rays now pass through where it was, and it is forgotten.
  const std::vector<Box> box{{{0.5, -0.3}, {0.7, 0.3}}};
  SafetyLayer gone;
  gone.AddScan(Scan({0, 0, 0}, box), {0, 0, 0}, 0.0);
  EXPECT_LT(gone.Limit({0.8, 0.0, 0.0}, {0, 0, 0}).forward, 0.8);
  gone.AddScan(Scan({0, 0, 0}, {}), {0, 0, 0}, kDt);
  EXPECT_EQ(gone.memory_size(), 0u);
  EXPECT_NEAR(gone.Limit({0.8, 0.0, 0.0}, {0, 0, 0}).forward, 0.8, 1e-9);
  // Hidden behind something nearer, it is kept.
  SafetyLayer hidden;
  hidden.AddScan(Scan({0, 0, 0}, box), {0, 0, 0}, 0.0);
  const size_t before = hidden.memory_size();
  const std::vector<Box> nearer{{{0.4, -0.5}, {0.45, 0.5}}, {{0.5, -0.3}, {0.7, 0.3}}};
  hidden.AddScan(Scan({0, 0, 0}, nearer), {0, 0, 0}, kDt);
  EXPECT_GE(hidden.memory_size(), before);
}

TEST(SafetyLayer, NeverAddsMotion) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Box> boxes;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d c(2.0 * u(rng), 2.0 * u(rng));
      if (c.norm() < 0.5) continue;
      boxes.push_back({c.array() - 0.1, c.array() + 0.1});
    }
    SafetyLayer safety;
    safety.AddScan(Scan({0, 0, 0}, boxes), {0, 0, 0}, 0.0);
    const BaseVelocity in{u(rng), u(rng), 1.5 * u(rng)};
    const BaseVelocity out = safety.Limit(in, {0, 0, 0});
    EXPECT_LE(std::abs(out.forward), std::abs(in.forward) + 1e-12);
    EXPECT_LE(std::abs(out.lateral), std::abs(in.lateral) + 1e-12);
    EXPECT_LE(std::abs(out.yaw_rate), std::abs(in.yaw_rate) + 1e-12);
    EXPECT_GE(out.forward * in.forward, 0.0);
    EXPECT_GE(out.lateral * in.lateral, 0.0);
    // Translation is scaled as a whole: the direction is kept.
    if (Speed(out) > 1e-6) {
      EXPECT_NEAR(out.forward * in.lateral - out.lateral * in.forward, 0.0, 1e-9);
    }
  }
}

TEST(SafetyLayer, FootprintGeometry) {
  EXPECT_NEAR(SafetyLayer::DistanceToFootprint({0.5, 0.0}, 0.285, 0.18), 0.215, 1e-12);
  EXPECT_NEAR(SafetyLayer::DistanceToFootprint({0.385, 0.28}, 0.285, 0.18), std::hypot(0.1, 0.1), 1e-12);
  EXPECT_LT(SafetyLayer::DistanceToFootprint({0.1, 0.0}, 0.285, 0.18), 0.0);
  EXPECT_NEAR(SafetyLayer::TravelToContact({1.0, 0.0}, {1.0, 0.0}, 0.285, 0.18), 0.715, 1e-12);
  EXPECT_TRUE(std::isinf(SafetyLayer::TravelToContact({1.0, 0.5}, {1.0, 0.0}, 0.285, 0.18)));
  EXPECT_TRUE(std::isinf(SafetyLayer::TravelToContact({-1.0, 0.0}, {1.0, 0.0}, 0.285, 0.18)));
  // Diagonally: contact once the point is within both slabs (the y slab is entered last).
  EXPECT_NEAR(SafetyLayer::TravelToContact({1.0, 1.0}, Eigen::Vector2d(1.0, 1.0).normalized(), 0.285, 0.18),
              std::sqrt(2.0) * (1.0 - 0.18), 1e-9);
}

}  // namespace
}  // namespace youbot::autonomy::control
