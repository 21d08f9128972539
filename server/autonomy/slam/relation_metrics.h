// The relation metric of Kuemmerle et al. 2009, "On measuring the accuracy of SLAM
// algorithms" (Autonomous Robots 27(4)).
//
// A relation (t1, t2, delta*) is the true pose of the robot at t2 in the frame of its
// pose at t1. For a trajectory x, delta = x(t1)^-1 * x(t2); the error is
// E = delta*^-1 * delta, with translational error |t(E)| (m) and absolute rotational
// error |theta(E)| (deg), reported as mean and standard deviation over all relations
// (the computation of Cartographer's compute_relations_metrics). Timestamps must match
// trajectory timestamps exactly (integer microseconds).
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_RELATION_METRICS_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_RELATION_METRICS_H_

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct Relation {
  int64_t t1_us = 0;
  int64_t t2_us = 0;
  Rigid2d relative;  // pose at t2 in the frame of the pose at t1
};

// Lines "t1 t2 x y z roll pitch yaw"; z, roll and pitch are ignored.
std::vector<Relation> ParseRelations(std::istream& in, int* malformed_lines = nullptr);
std::optional<std::vector<Relation>> ReadRelations(const std::string& path, std::string* error);

struct RelationMetrics {
  int num_relations = 0;  // in the file
  int num_evaluated = 0;  // both timestamps in the trajectory
  double translation_mean = 0.0;  // m
  double translation_std = 0.0;
  double translation_max = 0.0;
  double rotation_mean_deg = 0.0;
  double rotation_std_deg = 0.0;
  double rotation_max_deg = 0.0;
};

using TimedTrajectory = std::unordered_map<int64_t, Rigid2d>;  // timestamp (us) -> pose

// Relations whose timestamps are not both in the trajectory are skipped (counted).
RelationMetrics EvaluateRelations(const TimedTrajectory& trajectory, const std::vector<Relation>& relations);

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_RELATION_METRICS_H_
