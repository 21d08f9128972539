#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <string>

#include "server/autonomy/slam/carmen_runner.h"
#include "server/autonomy/slam/slam_2d.h"
#include "server/autonomy/slam/slam_options.h"
#include "tests/unit/slam/synthetic_world.h"

namespace youbot::autonomy::slam {
namespace {

using testing::SyntheticWorld;

// True poses along two laps of a closed route through the synthetic room, 4 cm apart,
// turning on the spot at the corners.
std::vector<Rigid2d> Route(int laps) {
  const std::vector<Eigen::Vector2d> waypoints = {{2, 2},     {3, 4.5}, {5, 6.0},   {7, 7.5}, {7.5, 5.2},
                                                  {9, 5.0},   {10.5, 4.5}, {8.5, 2.5}, {5.5, 3.8}, {3, 4.5}};
  std::vector<Rigid2d> poses;
  double heading = std::atan2(waypoints[1].y() - waypoints[0].y(), waypoints[1].x() - waypoints[0].x());
  for (int lap = 0; lap < laps; ++lap) {
    for (size_t w = 0; w < waypoints.size(); ++w) {
      const Eigen::Vector2d a = waypoints[w];
      const Eigen::Vector2d b = waypoints[(w + 1) % waypoints.size()];
      const double target = std::atan2(b.y() - a.y(), b.x() - a.x());
      while (std::abs(NormalizeAngle(target - heading)) > 0.06) {
        heading = NormalizeAngle(heading + std::copysign(0.06, NormalizeAngle(target - heading)));
        poses.emplace_back(a, heading);
      }
      heading = target;
      const int steps = static_cast<int>((b - a).norm() / 0.04);
      for (int i = 0; i < steps; ++i) poses.emplace_back(a + (b - a) * (static_cast<double>(i) / steps), heading);
    }
  }
  return poses;
}

struct SyntheticRun {
  double slam_mean_error = 0.0;
  double slam_max_error = 0.0;
  double odometry_mean_error = 0.0;
  std::vector<double> lap_mean_error;  // SLAM, per lap of the route
  int loop_closures = 0;
  double max_tick_ms = 0.0;
  size_t pending_searches_at_end = 0;  // before Finish
  int searches_at_end = 0;
};

// `after_scan(i, slam)` is called after the scan of route pose i, and once more with
// i = the route's length after Finish.
using ScanHook = std::function<void(size_t, const Slam2D&)>;

SyntheticRun RunSynthetic(const SlamOptions& options, unsigned seed, int laps = 2, const ScanHook& after_scan = {}) {
  const SyntheticWorld world = SyntheticWorld::Default();
  const std::vector<Rigid2d> truth = Route(laps);
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  Slam2D slam(options);
  Rigid2d odometry = Rigid2d::Identity();
  SyntheticRun run;
  double slam_sum = 0.0;
  double odom_sum = 0.0;
  const Rigid2d start_inverse = truth.front().inverse();
  for (size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) {
      const Rigid2d step = truth[i - 1].inverse() * truth[i];
      const double d = step.translation().norm();
      // Wheel odometry: 3% scale noise, a heading bias of 2 deg per metre, and noise.
      odometry = odometry * Rigid2d(step.translation() * (1.0 + 0.03 * unit(rng)) +
                                        Eigen::Vector2d(0.0, 0.005 * d * unit(rng)),
                                    step.rotation() * (1.0 + 0.02 * unit(rng)) + 0.035 * d + 0.002 * unit(rng));
    }
    SlamInput input;
    input.time = 0.05 * static_cast<double>(i);
    input.scan = world.Scan(truth[i], 684, 4.18879, 5.0, 0.01, &rng);
    input.odometry = odometry;
    const SlamUpdate update = slam.AddScan(input);
    if (after_scan) after_scan(i, slam);
    run.max_tick_ms = std::max(run.max_tick_ms, update.local_ms + update.global_ms);
    const Rigid2d expected = start_inverse * truth[i];
    odom_sum += (odometry.translation() - expected.translation()).norm();
  }
  run.pending_searches_at_end = slam.pose_graph().statistics().pending_searches;
  run.searches_at_end = slam.pose_graph().statistics().num_searches;
  slam.Finish();
  if (after_scan) after_scan(truth.size(), slam);
  const auto& nodes = slam.pose_graph().nodes();
  // Node times are 0.05 * index; every lap has the same number of poses.
  std::vector<double> lap_sum(laps, 0.0);
  std::vector<int> lap_nodes(laps, 0);
  for (const PoseGraphNode& node : nodes) {
    const size_t i = static_cast<size_t>(std::lround(node.time / 0.05));
    const double e = (node.global_pose.translation() - (start_inverse * truth[i]).translation()).norm();
    slam_sum += e;
    run.slam_max_error = std::max(run.slam_max_error, e);
    const size_t lap = i * laps / truth.size();
    lap_sum[lap] += e;
    ++lap_nodes[lap];
  }
  for (int lap = 0; lap < laps; ++lap) run.lap_mean_error.push_back(lap_sum[lap] / std::max(1, lap_nodes[lap]));
  run.slam_mean_error = slam_sum / nodes.size();
  run.odometry_mean_error = odom_sum / truth.size();
  run.loop_closures = slam.pose_graph().statistics().num_loop_closures;
  return run;
}

SlamOptions SyntheticOptions() {
  SlamOptions options;
  options.local.submaps.num_range_data = 30;
  return options;
}

TEST(Slam2D, MapsTheSyntheticRoomFarBetterThanOdometry) {
  const SyntheticRun run = RunSynthetic(SyntheticOptions(), 1);
  std::printf("synthetic: SLAM mean %.4f m (max %.4f), odometry mean %.4f m, %d loop closures, max tick %.1f ms\n",
              run.slam_mean_error, run.slam_max_error, run.odometry_mean_error, run.loop_closures, run.max_tick_ms);
  EXPECT_GT(run.loop_closures, 10);
  EXPECT_LT(run.slam_mean_error, 0.05);
  EXPECT_LT(run.slam_max_error, 0.15);
  EXPECT_LT(run.slam_mean_error, 0.2 * run.odometry_mean_error);
}

// With loop closure off, the error of local matching accumulates lap after lap; with it
// on, the later laps are tied back to the first.
TEST(Slam2D, WithoutLoopClosureTheErrorGrowsLapByLap) {
  constexpr int kLaps = 3;
  SlamOptions off = SyntheticOptions();
  off.pose_graph.loop_closure_enabled = false;
  const SyntheticRun without = RunSynthetic(off, 1, kLaps);
  const SyntheticRun with = RunSynthetic(SyntheticOptions(), 1, kLaps);
  for (int lap = 0; lap < kLaps; ++lap) {
    std::printf("lap %d: mean error without loop closure %.4f m, with %.4f m\n", lap + 1, without.lap_mean_error[lap],
                with.lap_mean_error[lap]);
  }
  EXPECT_EQ(without.loop_closures, 0);
  EXPECT_GT(without.lap_mean_error[kLaps - 1], 1.5 * without.lap_mean_error[0]);
  EXPECT_LT(with.lap_mean_error[kLaps - 1], 0.5 * without.lap_mean_error[kLaps - 1]);
}

// pose_graph.new_node_searches_first (on in the robot's defaults, off in SlamOptions)
// reorders the searches only: the two-lap run still closes loops and stays far better than
// odometry with it on.
TEST(Slam2D, NewNodeSearchesFirstStillClosesTheLoops) {
  SlamOptions options = SyntheticOptions();
  options.pose_graph.new_node_searches_first = true;
  EXPECT_TRUE(SlamOptionsFromJson(nlohmann::json::parse(R"({"pose_graph": {"new_node_searches_first": true}})"))
                  .pose_graph.new_node_searches_first);
  const SyntheticRun run = RunSynthetic(options, 1);
  std::printf("synthetic, new node first: SLAM mean %.4f m (max %.4f), odometry mean %.4f m, %d loop closures\n",
              run.slam_mean_error, run.slam_max_error, run.odometry_mean_error, run.loop_closures);
  EXPECT_GT(run.loop_closures, 10);
  EXPECT_LT(run.slam_mean_error, 0.2 * run.odometry_mean_error);
}

// pose_graph.max_searches_per_scan (off by default; measured no better in the real sim,
// see the README) runs queued searches on the scans between nodes: the backlog left at
// the end of one lap shrinks, more searches run while driving, and the run
// stays far better than odometry.
TEST(Slam2D, SearchesBetweenNodesDrainTheBacklog) {
  const SyntheticRun base = RunSynthetic(SyntheticOptions(), 1, 1);
  SlamOptions options = SyntheticOptions();
  options.pose_graph.max_searches_per_scan = 2;
  EXPECT_EQ(SlamOptionsFromJson(nlohmann::json::parse(R"({"pose_graph": {"max_searches_per_scan": 2}})"))
                .pose_graph.max_searches_per_scan,
            2);
  const SyntheticRun run = RunSynthetic(options, 1, 1);
  std::printf("synthetic, 2 searches per scan: SLAM mean %.4f m (max %.4f), %d loop closures, %d searches, %zu "
              "pending at the end (without: mean %.4f m, %d searches, %zu pending)\n",
              run.slam_mean_error, run.slam_max_error, run.loop_closures, run.searches_at_end,
              run.pending_searches_at_end, base.slam_mean_error, base.searches_at_end, base.pending_searches_at_end);
  EXPECT_GT(base.pending_searches_at_end, 0u);
  EXPECT_LT(run.pending_searches_at_end, base.pending_searches_at_end);
  EXPECT_GT(run.searches_at_end, base.searches_at_end);
  EXPECT_GT(run.loop_closures, 5);
  EXPECT_LT(run.slam_mean_error, 0.2 * run.odometry_mean_error);
}

// A landmark seen during the first lap (a point 1 m ahead of the base, as a table seen with
// the depth sensor) from the pose whose online estimate is worst, hung on the newest node
// then: the loop closures move that node, and MotionSince carries the landmark with it.
TEST(Slam2D, AnEstimateHungOnANodeFollowsTheOptimisation) {
  const std::vector<Rigid2d> truth = Route(2);
  const Rigid2d start_inverse = truth.front().inverse();
  const Eigen::Vector2d ahead(1.0, 0.0);
  std::optional<NodeAnchor> anchor;
  Eigen::Vector2d estimate = Eigen::Vector2d::Zero(), landmark = Eigen::Vector2d::Zero();
  double error_then = 0.0, error_moved = 0.0;
  RunSynthetic(SyntheticOptions(), 5, 2, [&](size_t i, const Slam2D& slam) {
    if (i < truth.size() / 2) {
      const Eigen::Vector2d seen = slam.global_pose() * ahead;
      const Eigen::Vector2d there = start_inverse * truth[i] * ahead;  // SLAM frame
      if ((seen - there).norm() > error_then) {
        error_then = (seen - there).norm();
        anchor = slam.NewestNode();
        estimate = seen;
        landmark = there;
      }
    } else if (i == truth.size() && anchor) {
      error_moved = (slam.MotionSince(*anchor) * estimate - landmark).norm();
    }
  });
  std::printf("landmark error: %.1f cm when seen, %.1f cm moved with its node after the second lap\n",
              100 * error_then, 100 * error_moved);
  ASSERT_TRUE(anchor.has_value());
  EXPECT_LT(error_moved, 0.5 * error_then);
}

TEST(SlamOptions, JsonRoundTripOverridesAndErrors) {
  SlamOptions defaults;
  const nlohmann::json j = SlamOptionsToJson(defaults);
  EXPECT_EQ(SlamOptionsToJson(SlamOptionsFromJson(j)), j);
  const SlamOptions changed = SlamOptionsFromJson(nlohmann::json::parse(
      R"({"local": {"submaps": {"num_range_data": 7}}, "pose_graph": {"loop_closure_loss": "cauchy"}})"));
  EXPECT_EQ(changed.local.submaps.num_range_data, 7);
  EXPECT_EQ(changed.pose_graph.loop_closure_loss, RobustLoss::kCauchy);
  EXPECT_EQ(changed.local.submaps.resolution, defaults.local.submaps.resolution);
  try {
    SlamOptionsFromJson(nlohmann::json::parse(R"({"local": {"submaps": {"num_range_dat": 7}}})"));
    FAIL() << "an unknown key must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("local.submaps.num_range_dat"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SlamOptionsFromJson(nlohmann::json::parse(R"({"pose_graph": {"optimize_every_n_nodes": 1.5}})")),
               std::invalid_argument);
}

#ifdef YOUBOT_SLAM_DATASETS_DIR
constexpr const char* kDatasets = YOUBOT_SLAM_DATASETS_DIR;
#else
constexpr const char* kDatasets = "";
#endif

TEST(CarmenSlam, IntelFirstScansStayAccurate) {
  const std::string log_path = std::string(kDatasets) + "/intel.clf.bz2";
  const std::string relations_path = std::string(kDatasets) + "/intel.relations";
  if (FILE* f = std::fopen(log_path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << "intel dataset not found at " << log_path << " (expected ../shared/datasets beside the repo)";
  }
  std::string error;
  const auto log = ReadCarmenLog(log_path, 1000, &error);
  ASSERT_TRUE(log) << error;
  ASSERT_EQ(log->scans.size(), 1000u);
  const auto relations = ReadRelations(relations_path, &error);
  ASSERT_TRUE(relations) << error;
  CarmenRunOptions options;
  const CarmenRunResult result = RunSlamOnCarmenLog(*log, options);
  const RelationMetrics slam = EvaluateRelations(result.slam, *relations);
  const RelationMetrics odometry = EvaluateRelations(result.odometry, *relations);
  std::printf("intel first 1000 scans: %d relations, SLAM %.4f +- %.4f m %.3f deg, odometry %.4f m %.3f deg\n",
              slam.num_evaluated, slam.translation_mean, slam.translation_std, slam.rotation_mean_deg,
              odometry.translation_mean, odometry.rotation_mean_deg);
  EXPECT_GT(slam.num_evaluated, 50);
  EXPECT_LT(slam.translation_mean, 0.04);
  EXPECT_LT(slam.rotation_mean_deg, 0.6);
  // The relations of this stretch are all shorter than 0.4 m (0.33 m on average): over
  // such steps the log's odometry is already within 2 cm, near the accuracy of the
  // relations themselves, so SLAM cannot halve it. Its heading is where odometry drifts.
  EXPECT_LE(slam.translation_mean, odometry.translation_mean);
  EXPECT_LT(slam.rotation_mean_deg, 0.5 * odometry.rotation_mean_deg);
}

}  // namespace
}  // namespace youbot::autonomy::slam
