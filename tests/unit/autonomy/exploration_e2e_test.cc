// End to end: the Autonomy facade explores synthetic houses to full coverage.
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/unit/autonomy/exploration_runner.h"

namespace youbot::autonomy::testing {
namespace {

void Print(const char* name, const ExplorationResult& r) {
  std::printf(
      "%-28s state=%d time=%.1fs coverage=%.4f (free %.4f) at60=%.3f at120=%.3f at180=%.3f contacts=%d "
      "min_clear=%.3f dist=%.1fm tick p50=%.2f p99=%.2f max=%.2f ms plan p50=%.2f p99=%.2f ms\n",
      name, static_cast<int>(r.state), r.time, r.coverage, r.free_coverage, r.coverage_at[0], r.coverage_at[1],
      r.coverage_at[2], r.contacts, r.min_clearance, r.distance, r.tick_p50, r.tick_p99, r.tick_max, r.plan_p50,
      r.plan_p99);
}

TEST(ExplorationEndToEnd, SmallHouseFullCoverage) {
  const ExplorationResult r = RunExploration(MakeHouse(10.0, 8.0, 3, 2, 1), "", 400.0);
  Print("small house", r);
  EXPECT_EQ(r.state, BehaviorState::kSucceeded);
  EXPECT_GE(r.coverage, 0.99);
  EXPECT_EQ(r.contacts, 0);
}

TEST(ExplorationEndToEnd, HouseFifteenMetresUnderThreeMinutes) {
  const ExplorationResult r = RunExploration(MakeHouse(15.0, 15.0, 3, 3, 2), "", 600.0);
  Print("15x15 house", r);
  EXPECT_EQ(r.state, BehaviorState::kSucceeded);
  EXPECT_GE(r.coverage, 0.99);
  EXPECT_EQ(r.contacts, 0);
  EXPECT_LT(r.time, 180.0);
}

}  // namespace
}  // namespace youbot::autonomy::testing
