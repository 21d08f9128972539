// LoopClosureGate2D: implausible corrections are rejected, large ones need a high score
// or a second candidate that agrees, small ones pass.
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "server/autonomy/slam/loop_closure_gate_2d.h"
#include "server/autonomy/slam/pose_graph_2d.h"

namespace youbot::autonomy::slam {
namespace {

LoopClosureCandidate Candidate(int node, double dx, double dyaw, float score, double distance) {
  LoopClosureCandidate c;
  c.node_id = node;
  c.submap_id = 0;
  c.score = score;
  c.correction = Rigid2d(dx, 0.0, dyaw);
  c.distance = distance;
  return c;
}

TEST(LoopClosureGate, RejectsCorrectionsBeyondThePlausibleDrift) {
  LoopClosureGate2D gate;  // 0.25 m + 0.02 m/m, 0.03 rad + 0.002 rad/m
  // A 2 m alias after 10 m of travel: far beyond 0.45 m, whatever the score.
  EXPECT_TRUE(gate.Check(Candidate(10, 2.0, 0.0, 0.95f, 10.0)).empty());
  EXPECT_TRUE(gate.Check(Candidate(11, 0.0, 0.2, 0.95f, 10.0)).empty());
  EXPECT_EQ(gate.statistics().rejected_implausible, 2);
  // After 100 m the same 2 m is plausible (2.25 m), but large: held, not accepted.
  EXPECT_TRUE(gate.Check(Candidate(12, 2.0, 0.0, 0.6f, 100.0)).empty());
  EXPECT_EQ(gate.statistics().held, 1);
}

TEST(LoopClosureGate, SmallCorrectionsPassAndLargeOnesNeedAScoreOrAgreement) {
  LoopClosureGate2D gate;
  ASSERT_EQ(gate.Check(Candidate(5, 0.05, 0.005, 0.56f, 10.0)).size(), 1u);  // 0.05 < 0.5 * 0.45
  ASSERT_EQ(gate.Check(Candidate(6, 0.35, 0.0, 0.75f, 10.0)).size(), 1u);   // large, high score
  EXPECT_TRUE(gate.Check(Candidate(7, 0.35, 0.0, 0.60f, 10.0)).empty());    // large, low score: held
  // A disagreeing neighbour is held in its place.
  EXPECT_TRUE(gate.Check(Candidate(9, -0.35, 0.0, 0.60f, 10.0)).empty());
  // One that agrees (same correction within 0.1 m) confirms it: both are accepted.
  const auto both = gate.Check(Candidate(12, -0.30, 0.01, 0.62f, 10.0));
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].node_id, 9);
  EXPECT_EQ(both[1].node_id, 12);
  EXPECT_EQ(gate.statistics().confirmed, 1);
  // Too far along the trajectory to count as agreement.
  EXPECT_TRUE(gate.Check(Candidate(40, 0.35, 0.0, 0.60f, 10.0)).empty());
  EXPECT_TRUE(gate.Check(Candidate(80, 0.35, 0.0, 0.60f, 10.0)).empty());
}

TEST(LoopClosureGate, DisabledAcceptsEverything) {
  LoopClosureGateOptions options;
  options.enabled = false;
  LoopClosureGate2D gate(options);
  EXPECT_EQ(gate.Check(Candidate(1, 3.0, 0.5, 0.56f, 0.0)).size(), 1u);
}

// A long loop (aces: 2.2 m of drift after about 1000 s) whose end was tied just before
// to a recent submap. The distance the pose graph used to give the gate, the path to the
// nearest closure's node (5 m here), bounded the correction at 0.35 m and rejected the
// true closure; through the graph the path back to the first submap is 945.5 m.
TEST(LoopClosureGate, TheDriftOfALongLoopCountsThroughTheGraph) {
  // Nodes 1 m apart; submaps of 20 nodes, a new one every 10 (two overlap), as local SLAM.
  std::vector<double> distance(1000);
  for (int i = 0; i < 1000; ++i) distance[i] = i;
  std::vector<std::pair<int, int>> submaps;
  for (int first = 0; first + 19 < 1000; first += 10) submaps.push_back({first, first + 19});
  const int recent = 95;  // nodes 950..969
  const int old = 1;      // nodes 10..29
  std::vector<std::pair<int, int>> closures = {{990, recent}};
  // Without closures: the path to the submap's nearest node.
  EXPECT_DOUBLE_EQ(PathDistanceThroughClosures(distance, submaps, std::vector<std::pair<int, int>>{}, 995, 0), 995.0 - 19.0);
  // Tied to the recent submap: 5 m to node 990, 9.5 m (half of 950..969) to node 950, then
  // along the trajectory to node 19.
  const double d = PathDistanceThroughClosures(distance, submaps, closures, 995, 0);
  EXPECT_DOUBLE_EQ(d, 5.0 + 9.5 + (950.0 - 19.0));
  LoopClosureGate2D gate;
  EXPECT_TRUE(gate.Check(Candidate(995, 2.2, 0.0, 0.6f, 995.0 - 990.0)).empty());  // the former d
  EXPECT_EQ(gate.statistics().rejected_implausible, 1);
  // 2.2 m < 0.5 * (0.25 + 0.02 * 945.5): accepted without confirmation.
  EXPECT_EQ(gate.Check(Candidate(996, 2.2, 0.0, 0.6f, d)).size(), 1u);
  // Once the end is tied to the old submap itself, the loop is short again.
  closures.push_back({997, old});
  EXPECT_DOUBLE_EQ(PathDistanceThroughClosures(distance, submaps, closures, 998, 0), 1.0 + 9.5);
}

}  // namespace
}  // namespace youbot::autonomy::slam
