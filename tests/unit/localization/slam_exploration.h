// Runs the Autonomy facade's explore behaviour in a synthetic house in a localization
// mode without continuous GPS, with slipping wheel encoders, and scores the estimate
// against the truth: ATE of the optimised trajectory, final heading error, coverage of
// the reachable free area, and compute per tick.
#ifndef YOUBOT_TESTS_UNIT_LOCALIZATION_SLAM_EXPLORATION_H_
#define YOUBOT_TESTS_UNIT_LOCALIZATION_SLAM_EXPLORATION_H_

#include <cmath>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/localization/mecanum_odometry.h"
#include "server/autonomy/localization/pose_2d.h"
#include "tests/unit/autonomy/exploration_runner.h"
#include "tests/unit/autonomy/synthetic_world.h"
#include "tests/unit/localization/rigid_alignment_2d.h"

namespace youbot::autonomy::testing {

// Wheel encoders that slip: each wheel's increment is scaled by its own fixed error and
// by tick noise, so dead reckoning drifts in heading and distance.
class SlippingEncoders {
 public:
  explicit SlippingEncoders(double slip = 1.0, uint32_t seed = 3) : slip_(slip), rng_(seed) {}
  WheelEncoders Read(const WheelEncoders& truth) {
    if (!last_) {
      last_ = truth;
      out_ = truth;
      return out_;
    }
    static constexpr double kScale[4] = {0.010, -0.012, 0.006, -0.004};
    std::normal_distribution<double> noise(0.0, 0.01);
    for (int i = 0; i < 4; ++i) {
      const double d = truth.angles[i] - last_->angles[i];
      out_.angles[i] += d * (1.0 + slip_ * (kScale[i] + noise(rng_)));
    }
    out_.stamp = truth.stamp;
    last_ = truth;
    return out_;
  }

 private:
  double slip_;
  std::mt19937 rng_;
  std::optional<WheelEncoders> last_;
  WheelEncoders out_;
};

// CPU time of the calling thread, ms (other processes on a loaded machine do not count).
inline double SlamThreadCpuMs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct SlamExplorationResult {
  BehaviorState state = BehaviorState::kIdle;
  double time = 0.0;
  double coverage = 0.0;
  double ate_rmse = 0.0, ate_max = 0.0;         // optimised nodes vs truth, m
  double odometry_rmse = 0.0;                    // dead reckoning at the same times, m
  double heading_error_deg = 0.0;                // final estimate, after the alignment
  double raw_heading_error_deg = 0.0;            // final estimate, in the map frame as is
  double node_heading_error_deg = 0.0;           // last optimised node, after the alignment
  double first_half_rmse = 0.0, second_half_rmse = 0.0;  // nodes by time
  int nodes = 0;
  std::vector<double> navigation_ms, optimization_ms;  // per tick, facade wall time
  std::vector<double> navigation_cpu_ms, optimization_cpu_ms;  // per tick, thread CPU time
  double final_sigma = 0.0;                      // reported position sigma at the end
  double max_pose_step = 0.0;                    // largest tick-to-tick change of the estimate beyond the truth's, m
};

// SlippingEncoders are far worse than the robot's (per-wheel scale errors up to 1.2 % and
// 1 % noise per tick, against 0.03-0.06 % per metre), so local matching here keeps the
// online correlative search, a soft prior towards the prediction (10 / 5) and soft
// odometry edges in the pose graph (10 / 20), where the robot's defaults weight its
// odometry by its calibration (10000, no search). `options_json` goes over this.
inline nlohmann::json SlippingEncoderSlamOptions() {
  return nlohmann::json::parse(R"({"slam": {"slam": {
      "local": {"use_online_correlative_scan_matching": true,
                "gauss_newton_scan_matcher": {"translation_weight": 10.0, "rotation_weight": 5.0}},
      "pose_graph": {"odometry_translation_weight": 10.0, "odometry_rotation_weight": 20.0}}}})");
}

inline SlamExplorationResult RunSlamExploration(const WorldLayout& layout, LocalizationMode mode,
                                                const std::string& options_json = "", double time_limit = 400.0,
                                                double slip = 1.0, uint32_t encoder_seed = 3) {
  SyntheticWorld world(layout);
  nlohmann::json options = SlippingEncoderSlamOptions();
  if (!options_json.empty()) options.merge_patch(nlohmann::json::parse(options_json));
  Autonomy autonomy(mode, options.dump());
  SlippingEncoders encoders(slip, encoder_seed);
  localization::MecanumOdometry dead_reckoning;
  const auto truth_cells = ReachableFree(world);
  const Eigen::Vector3d start = layout.start;
  std::vector<Eigen::Vector3d> truth_map;  // per tick, in the map frame (the start pose)
  std::vector<Eigen::Vector3d> odometry;   // per tick
  SlamExplorationResult result;
  constexpr double kDt = 0.05;
  bool started = false;
  Eigen::Vector3d previous_estimate = Eigen::Vector3d::Zero();
  double last_fix = -1e9;
  while (world.time() < time_limit) {
    SensorFrame sensors = world.Sensors();
    sensors.wheels = encoders.Read(sensors.wheels);
    if (mode == LocalizationMode::kNone) {
      sensors.gps.position.reset();
      sensors.gps.yaw.reset();
    } else if (mode == LocalizationMode::kGpsAlways || sensors.time - last_fix >= 60.0 - 1e-9) {
      last_fix = sensors.time;
    } else {
      sensors.gps.position.reset();
    }
    dead_reckoning.Update(sensors.wheels);
    truth_map.push_back(localization::Between(start, world.pose()));
    odometry.push_back(dead_reckoning.pose());
    const double cpu_start = SlamThreadCpuMs();
    autonomy.Observe(sensors);
    if (!started) {
      autonomy.StartExplore({});
      started = true;
    }
    const CommandFrame command = autonomy.Act(sensors);
    const double cpu = SlamThreadCpuMs() - cpu_start;
    (autonomy.last_tick_optimized() ? result.optimization_ms : result.navigation_ms).push_back(autonomy.last_tick_ms());
    (autonomy.last_tick_optimized() ? result.optimization_cpu_ms : result.navigation_cpu_ms).push_back(cpu);
    const Eigen::Vector3d estimate = autonomy.pose().pose;
    if (truth_map.size() > 1) {
      const Eigen::Vector2d truth_step = truth_map.back().head<2>() - truth_map[truth_map.size() - 2].head<2>();
      const double step = ((estimate - previous_estimate).head<2>() - truth_step).norm();
      result.max_pose_step = std::max(result.max_pose_step, step);
    }
    previous_estimate = estimate;
    world.Apply(command.base, kDt);
    if (autonomy.status().state != BehaviorState::kRunning) break;
  }
  result.state = autonomy.status().state;
  result.time = world.time();
  result.final_sigma = std::sqrt(autonomy.pose().covariance(0, 0));

  // Coverage of the reachable free area, the map read through the map frame (the start pose).
  const MapView map = autonomy.map();
  int known = 0;
  for (const auto& p : truth_cells) {
    const Eigen::Vector2d m = localization::Between(start, Eigen::Vector3d(p.x(), p.y(), 0)).head<2>();
    const int x = static_cast<int>(std::floor((m.x() - map.origin.x()) / map.resolution));
    const int y = static_cast<int>(std::floor((m.y() - map.origin.y()) / map.resolution));
    if (x < 0 || y < 0 || x >= map.width || y >= map.height) continue;
    if (map.cells[y * map.width + x] >= 0) ++known;
  }
  result.coverage = static_cast<double>(known) / truth_cells.size();

  // ATE of the optimised nodes; NONE after one rigid alignment, GPS_PERIODIC as is.
  const auto nodes = autonomy.trajectory();
  result.nodes = static_cast<int>(nodes.size());
  std::vector<Eigen::Vector2d> est, tru, odo;
  std::vector<size_t> ticks;
  for (const auto& [time, pose] : nodes) {
    const size_t i = std::min(truth_map.size() - 1, static_cast<size_t>(std::lround(time / kDt)));
    est.push_back(pose.head<2>());
    tru.push_back(truth_map[i].head<2>());
    odo.push_back(odometry[i].head<2>());
    ticks.push_back(i);
  }
  if (est.empty()) return result;
  const Eigen::Vector3d align = mode == LocalizationMode::kNone ? youbot::test::AlignRigid2D(est, tru) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d odo_align = youbot::test::AlignRigid2D(odo, tru);
  double sum = 0.0, odo_sum = 0.0, first = 0.0, second = 0.0;
  int n_first = 0, n_second = 0;
  for (size_t k = 0; k < est.size(); ++k) {
    const double e = (localization::TransformPoint(align, est[k]) - tru[k]).norm();
    sum += e * e;
    result.ate_max = std::max(result.ate_max, e);
    odo_sum += (localization::TransformPoint(odo_align, odo[k]) - tru[k]).squaredNorm();
    if (k < est.size() / 2) {
      first += e * e;
      ++n_first;
    } else {
      second += e * e;
      ++n_second;
    }
  }
  result.ate_rmse = std::sqrt(sum / est.size());
  result.odometry_rmse = std::sqrt(odo_sum / est.size());
  result.first_half_rmse = std::sqrt(first / std::max(1, n_first));
  result.second_half_rmse = std::sqrt(second / std::max(1, n_second));
  const double raw = autonomy.pose().pose.z();
  result.raw_heading_error_deg =
      std::abs(localization::NormalizeAngle(raw - truth_map.back().z())) * 180.0 / std::numbers::pi;
  result.node_heading_error_deg =
      std::abs(localization::NormalizeAngle(nodes.back().second.z() + align.z() - truth_map[ticks.back()].z())) * 180.0 /
      std::numbers::pi;
  const double heading = autonomy.pose().pose.z() + align.z();
  result.heading_error_deg =
      std::abs(localization::NormalizeAngle(heading - truth_map.back().z())) * 180.0 / std::numbers::pi;
  return result;
}

}  // namespace youbot::autonomy::testing

#endif  // YOUBOT_TESTS_UNIT_LOCALIZATION_SLAM_EXPLORATION_H_
