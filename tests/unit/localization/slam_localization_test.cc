// The Autonomy facade explores a synthetic house without continuous GPS (modes NONE and
// GPS_PERIODIC) on slipping wheels; SLAM keeps the estimate within centimetres.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/localization/slam_exploration.h"

namespace youbot::autonomy::testing {
namespace {

void Print(const char* name, const SlamExplorationResult& r) {
  std::printf(
      "%-24s state=%d time=%.1fs coverage=%.4f nodes=%d ATE rmse=%.4f max=%.4f m (odometry %.4f) halves %.4f/%.4f "
      "heading=%.3f deg sigma=%.3f step=%.4f nav p99=%.2f opt p99=%.2f ms (cpu %.2f / %.2f)\n",
      name, static_cast<int>(r.state), r.time, r.coverage, r.nodes, r.ate_rmse, r.ate_max, r.odometry_rmse,
      r.first_half_rmse, r.second_half_rmse, r.heading_error_deg, r.final_sigma, r.max_pose_step,
      Percentile(r.navigation_ms, 0.99), Percentile(r.optimization_ms, 0.99), Percentile(r.navigation_cpu_ms, 0.99),
      Percentile(r.optimization_cpu_ms, 0.99));
}

WorldLayout House() { return MakeHouse(10.0, 8.0, 3, 2, 1); }

TEST(SlamLocalization, NoGpsExploresTheHouseWithCentimetreError) {
  const SlamExplorationResult r = RunSlamExploration(House(), LocalizationMode::kNone);
  Print("NONE", r);
  EXPECT_EQ(r.state, BehaviorState::kSucceeded);
  EXPECT_GE(r.coverage, 0.98);
  EXPECT_LE(r.ate_rmse, 0.05);
  EXPECT_LE(r.ate_max, 0.15);
  EXPECT_LE(r.heading_error_deg, 1.0);
  EXPECT_LT(r.ate_rmse, r.odometry_rmse);
}

TEST(SlamLocalization, PeriodicGpsExploresTheHouseWithoutJumps) {
  const SlamExplorationResult r = RunSlamExploration(House(), LocalizationMode::kGpsPeriodic);
  Print("GPS_PERIODIC", r);
  EXPECT_EQ(r.state, BehaviorState::kSucceeded);
  EXPECT_GE(r.coverage, 0.98);
  EXPECT_LE(r.ate_rmse, 0.05);
  EXPECT_LE(r.ate_max, 0.15);
  EXPECT_LE(r.heading_error_deg, 1.0);
  // The reported pose moves with the robot: no tick jumps by more than 2 cm beyond it.
  EXPECT_LT(r.max_pose_step, 0.02);
}

// The 15 x 15 m house: long loops between revisits, wheels slipping 3x the default.
WorldLayout LargeHouse() { return MakeHouse(15.0, 15.0, 3, 3, 2); }

TEST(SlamLocalization, ThreeTimesTheWheelSlipStaysWithinTenCentimetres) {
  const SlamExplorationResult with = RunSlamExploration(LargeHouse(), LocalizationMode::kNone, "", 600.0, 3.0);
  Print("NONE slip x3", with);
  EXPECT_EQ(with.state, BehaviorState::kSucceeded);
  EXPECT_LE(with.ate_rmse, 0.10);
  EXPECT_LT(with.ate_rmse, with.odometry_rmse);
}

// More routes with 3x slip: other houses and encoder seeds stay within the 10 cm bar and
// far below dead reckoning. (Closures against no closures is measured, not asserted: on
// houses 2, 3 and 4 closures gave 5.4 / 5.4 / 4.9 cm against 3.7 / 5.0 / 5.7 cm without;
// see server/autonomy/slam/README.md.) YOUBOT_SLAM_ROUTES=a:b,c:d (house seed : encoder
// seed) replaces the list; YOUBOT_SLAM_COMPARE=1 also runs each without closures;
// YOUBOT_SLAM_OPTIONS gives other options for the runs with closures.
TEST(SlamLocalization, ThreeTimesTheSlipOnOtherRoutesStaysWithinTheBar) {
  std::vector<std::pair<uint32_t, uint32_t>> routes = {{4, 7}};
  if (const char* env = std::getenv("YOUBOT_SLAM_ROUTES")) {
    routes.clear();
    const std::string list(env);
    for (size_t pos = 0; pos < list.size();) {
      const size_t end = std::min(list.find(',', pos), list.size());
      const std::string item = list.substr(pos, end - pos);
      const size_t colon = item.find(':');
      routes.emplace_back(std::stoul(item.substr(0, colon)), std::stoul(item.substr(colon + 1)));
      pos = end + 1;
    }
  }
  const std::string no_closure = R"({"slam": {"slam": {"pose_graph": {"loop_closure_enabled": false}}}})";
  const char* options = std::getenv("YOUBOT_SLAM_OPTIONS");
  const bool compare = std::getenv("YOUBOT_SLAM_COMPARE") != nullptr;
  for (const auto& [house, encoder] : routes) {
    const WorldLayout layout = MakeHouse(15.0, 15.0, 3, 3, house);
    const std::string label = "house " + std::to_string(house) + " encoders " + std::to_string(encoder);
    const SlamExplorationResult with =
        RunSlamExploration(layout, LocalizationMode::kNone, options ? options : "", 600.0, 3.0, encoder);
    Print((label + " closures").c_str(), with);
    EXPECT_EQ(with.state, BehaviorState::kSucceeded) << label;
    EXPECT_LE(with.ate_rmse, 0.10) << label;
    EXPECT_LT(with.ate_rmse, 0.1 * with.odometry_rmse) << label;
    if (compare) {
      const SlamExplorationResult without =
          RunSlamExploration(layout, LocalizationMode::kNone, no_closure, 600.0, 3.0, encoder);
      Print((label + " none").c_str(), without);
    }
  }
}

}  // namespace
}  // namespace youbot::autonomy::testing
