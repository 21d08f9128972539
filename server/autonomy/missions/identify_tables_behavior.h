// IdentifyTablesBehavior: find the round tables on the explored map, look at each one with
// the depth sensor and classify it (EMPTY / EASY / HARD).
//
// Phases, per tick:
//   detecting   circular Hough candidates on the occupancy grid (perception/table_detector),
//               best first, at most max_candidates;
//   planning    viewing poses on a circle standoff metres outside the candidate's edge,
//               nearest bearing to the robot first, then alternately either side of it; a
//               pose counts when its costmap cell lets the base turn and the straight line
//               to the table crosses no occupied cell; the first one the global planner
//               reaches is taken (another angle when the path fails or the base gets stuck);
//   approaching follow the path (holonomic path follower) facing the table;
//   backing off no progress along the path for stuck_timeout (e.g. a turn the safety
//               layer stops beside a wall while the way lies in the lidar's blind sector):
//               back off for backoff_time straight away from the nearest remembered
//               point, then plan again (the same candidate, another attempt);
//   scanning    stop, point the casing at the table (pan from the casing axis) and take the
//               scans: one at the whole-table view angle, then detail scans at the narrow
//               angle across the table, each once the casing has settled at its pan;
//   analysing   stitch the scans with the pose they were taken at (the sim already applies
//               the pan), refine the table circle from the top and side points, segment and
//               classify the objects (perception/table_classifier). A candidate whose
//               analysis finds no table top is dropped as a false Hough hit. With
//               views_with_objects > 1 a table with objects is looked at again from
//               second_view_offset further round and the scans of all views are analysed
//               together (off by default: the views' pose estimates disagree by enough to
//               fit some objects twice, which reads as touching objects).
// It succeeds after every candidate was visited or expected_tables tables were found, and
// fails when the map has no candidate at all or no table could be confirmed.
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_IDENTIFY_TABLES_BEHAVIOR_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_IDENTIFY_TABLES_BEHAVIOR_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/control/holonomic_path_follower.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/perception/depth_cloud.h"
#include "server/autonomy/perception/perception_json.h"
#include "server/autonomy/perception/table_classifier.h"
#include "server/autonomy/perception/table_detector.h"
#include "server/autonomy/planning/theta_star_planner.h"

namespace youbot::autonomy::missions {

struct IdentifyTablesOptions {
  perception::TableDetectorOptions detector;
  perception::TableAnalysisOptions analysis;
  perception::StitchOptions stitch;
  planning::ThetaStarOptions theta_star;
  control::PathFollowerOptions follower;
  int expected_tables = 3;        // the house always has three
  int max_candidates = 8;         // Hough candidates visited at most
  double standoff = 0.6;          // m from the table edge to the base centre
  int bearings = 16;              // viewing angles tried around a table
  double casing_x = -0.2;         // m, casing axis in the base frame
  double wide_view = 0.785398;    // rad (pi/4), whole-table scan
  double detail_view = 0.392699;  // rad (pi/8), detail scans
  std::vector<double> detail_pans = {-0.2, 0.0, 0.2};  // rad, offsets of the detail scans
  double pan_tolerance = 0.01;    // rad, the casing has settled
  double pan_timeout = 3.0;       // s, scan anyway after this
  double depth_timeout = 1.0;     // s to wait for a requested scan
  double settle_speed = 0.03;     // m/s, the base counts as stopped below this
  double stuck_timeout = 6.0;     // s without stuck_progress
  double stuck_progress = 0.15;   // m
  double backoff_speed = 0.15;    // m/s
  double backoff_time = 1.0;      // s
  int max_attempts = 4;           // plans per candidate before it is skipped
  int views_with_objects = 1;     // viewpoints of a table with objects (stitched together)
  double second_view_offset = 2.0944;  // rad (120 deg) around the table from the first view
  double escape_radius = 0.35;    // m, the line check ignores blocked cells this close
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(IdentifyTablesOptions, detector, analysis, stitch, theta_star,
                                                follower, expected_tables, max_candidates, standoff, bearings,
                                                casing_x, wide_view, detail_view, detail_pans, pan_tolerance,
                                                pan_timeout, depth_timeout, settle_speed, stuck_timeout,
                                                stuck_progress, backoff_speed, backoff_time, max_attempts, views_with_objects,
                                                second_view_offset, escape_radius)

struct IdentifyTickInput {
  double time = 0.0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  // map frame
  BaseVelocity measured;                           // odometry, base frame
  BaseVelocity previous;                           // the last command sent
  double dt = 0.05;
  const SensorFrame* sensors = nullptr;
};

// An object estimate as the facade reports it (TableReport::objects, ObjectTransferReport::seen):
// size = (base_size, base_size, height when standing, else its length).
ObservedObjectReport ToObservedObject(const perception::ObjectEstimate& e, double base_size);

class IdentifyTablesBehavior {
 public:
  IdentifyTablesBehavior(const IdentifyTablesOptions& options, double start_time);

  // The commands for this tick (base before `safety` limits it, casing pan, depth
  // requests); `safety` is the layer that limits the base (read only, for backing off).
  CommandFrame Tick(const IdentifyTickInput& input, const mapping::Mapper& mapper,
                    const control::SafetyLayer& safety);

  const BehaviorStatus& status() const { return status_; }
  void Cancel();
  const planning::Path& path() const { return follower_.path(); }
  std::optional<Eigen::Vector2d> goal() const { return goal_; }
  uint64_t plan_version() const { return plan_version_; }
  // Tables confirmed so far (the result once the behaviour succeeded).
  const std::vector<TableReport>& tables() const { return tables_; }
  // The Hough candidates found at the start.
  const std::vector<perception::TableCandidate>& candidates() const { return candidates_; }

 private:
  enum class Phase { kDetecting, kPlanning, kApproaching, kBackingOff, kScanning, kDone };

  void Detect(const mapping::Mapper& mapper);
  bool PlanView(const IdentifyTickInput& input, const mapping::Mapper& mapper);
  // Analyses the scans of the current candidate; with objects seen and a view left, plans
  // the next view instead of recording the result.
  void FinishScans();
  void Record(const perception::TableAnalysis& analysis);
  void NextCandidate();
  void Finish(BehaviorState state, const std::string& error = {});
  void UpdateStatus();
  double PanTowards(const Eigen::Vector3d& pose, const Eigen::Vector2d& target) const;

  IdentifyTablesOptions options_;
  planning::ThetaStarPlanner planner_;
  control::HolonomicPathFollower follower_;
  BehaviorStatus status_;
  Phase phase_ = Phase::kDetecting;
  std::vector<perception::TableCandidate> candidates_;
  size_t current_ = 0;
  int attempts_ = 0;
  std::vector<double> tried_bearings_;
  std::optional<double> preferred_bearing_;  // where the next view should be, when set
  double view_bearing_ = 0.0;                // bearing of the current view
  int views_done_ = 0;
  std::optional<perception::TableAnalysis> pending_;  // analysis of the views so far
  std::optional<Eigen::Vector2d> goal_;
  double progress_time_ = 0.0;
  double best_remaining_ = 1e9;
  Eigen::Vector2d backoff_direction_ = Eigen::Vector2d(-1.0, 0.0);  // base frame
  double backoff_until_ = 0.0;
  // Scanning state.
  int scan_index_ = 0;
  bool scan_requested_ = false;
  double phase_time_ = 0.0;
  double pan_target_ = 0.0;
  double base_pan_ = 0.0;
  std::vector<perception::PosedCloud> clouds_;
  std::vector<TableReport> tables_;
  uint64_t plan_version_ = 0;
  bool line_check_bound_ = false;
};

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_IDENTIFY_TABLES_BEHAVIOR_H_
