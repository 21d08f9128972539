// LoopClosureGate2D: a plausibility check of loop-closure candidates before they enter
// the pose graph, against aliases that score well in houses of long straight walls.
//
// A candidate (node matched against a submap) implies a correction: the node's global
// pose as the match puts it, minus its current global estimate. Local SLAM drifts
// slowly, so a true closure can only correct what drifted since the node was last tied
// to the graph. Steps for each candidate:
//   (1) the distance d the robot travelled since the last constraint: the path length
//       (along local SLAM's trajectory) between the node and the submap's nodes, or
//       between the node and the nearest node tied by an accepted closure, whichever is
//       shorter;
//   (2) reject when the correction exceeds the plausible drift, floor + rate x d, in
//       translation or in rotation;
//   (3) a correction above `large_correction` of that bound is accepted only with a
//       score of at least `high_score`, or when another candidate of a node at most
//       `agreement_nodes` away implies the same correction (within `agreement_translation`
//       / `agreement_rotation`): then both are accepted; otherwise it is held as the
//       pending candidate that a later one may confirm;
//   (4) everything else passes. The robust loss of the optimiser still applies.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_LOOP_CLOSURE_GATE_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_LOOP_CLOSURE_GATE_2D_H_

#include <optional>
#include <vector>

#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct LoopClosureGateOptions {
  bool enabled = true;
  double translation_floor = 0.25;    // m
  double translation_rate = 0.02;     // m of plausible drift per m travelled
  double rotation_floor = 0.03;       // rad
  double rotation_rate = 0.002;       // rad per m travelled
  double large_correction = 0.5;      // fraction of the bound that needs confirmation
  double high_score = 0.7;            // score that needs no confirmation
  int agreement_nodes = 15;           // how far apart two agreeing candidates' nodes may be
  double agreement_translation = 0.1; // m
  double agreement_rotation = 0.03;   // rad
};

struct LoopClosureCandidate {
  int node_id = 0;
  int submap_id = 0;
  float score = 0.0f;
  Rigid2d relative_pose;  // the match: node in the submap frame (passed through)
  // The implied global node pose minus the current one: (dx, dy) in the global frame, dyaw.
  Rigid2d correction;
  double distance = 0.0;  // d of step (1), m
};

struct LoopClosureGateStatistics {
  int accepted = 0;
  int rejected_implausible = 0;  // step 2
  int confirmed = 0;             // step 3, by agreement
  int held = 0;                  // step 3, waiting (some are never confirmed)
};

class LoopClosureGate2D {
 public:
  explicit LoopClosureGate2D(const LoopClosureGateOptions& options = {}) : options_(options) {}

  // The candidates to add now: none, this one, or this one and the pending one it
  // confirmed.
  std::vector<LoopClosureCandidate> Check(const LoopClosureCandidate& candidate);

  // The bound of step 2 for a distance travelled.
  double TranslationBound(double distance) const {
    return options_.translation_floor + options_.translation_rate * distance;
  }
  double RotationBound(double distance) const { return options_.rotation_floor + options_.rotation_rate * distance; }

  const LoopClosureGateStatistics& statistics() const { return statistics_; }

 private:
  LoopClosureGateOptions options_;
  std::optional<LoopClosureCandidate> pending_;
  LoopClosureGateStatistics statistics_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_LOOP_CLOSURE_GATE_2D_H_
