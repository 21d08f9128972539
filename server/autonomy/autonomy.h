// Autonomy: the whole on-board stack behind one facade, fed only by RobotIO readings.
//
// Each 50 ms tick the server calls Observe() with the sensor frame (localization and
// mapping update), then Act() for the commands of the active behaviour. Behaviours
// (explore, and later identify-tables and transfer-objects) are started and cancelled
// here; the mission runner in server/missions maps them to API missions.
#ifndef YOUBOT_SERVER_AUTONOMY_AUTONOMY_H_
#define YOUBOT_SERVER_AUTONOMY_AUTONOMY_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy {

enum class LocalizationMode { kGpsAlways, kGpsPeriodic, kNone };

// The robot's pose estimate in the map frame: (x, y, yaw) and its 3x3 covariance.
struct PoseEstimate {
  double stamp = 0.0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  BaseVelocity velocity;  // measured by odometry, base frame
};

// A copy of the map for publishing, in ROS OccupancyGrid convention.
struct MapView {
  uint64_t version = 0;
  double stamp = 0.0;
  double resolution = 0.05;                          // m/cell
  int width = 0;                                     // cells along x
  int height = 0;                                    // cells along y
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // outer corner of cell (0, 0)
  std::vector<int8_t> cells;                         // -1 unknown, 0..100 occupied
  std::vector<Eigen::Vector2d> path;                 // the planned path
  std::vector<std::pair<Eigen::Vector2d, int>> frontiers;  // centroid, cells
  bool has_goal = false;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
};

enum class BehaviorState { kIdle, kRunning, kSucceeded, kFailed, kCanceled };

struct BehaviorStatus {
  BehaviorState state = BehaviorState::kIdle;
  std::string phase;
  std::string error;          // what went wrong and what to do, when kFailed
  double fraction = 0.0;      // 0..1
  double known_free_area = 0.0;  // m^2
  double distance_travelled = 0.0;  // m
  int frontier_count = 0;
  double started = 0.0;       // sim time
};

struct ExploreOptions {
  double max_duration = 0.0;  // s of sim time, 0 = no limit
};

// Tables found by the identify-tables behaviour (map frame).
enum class TableKind { kUnknown, kEmpty, kEasy, kHard };
enum class ObjectShapeGuess { kUnknown, kBox, kCylinder };

struct ObservedObjectReport {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, centre of the object's volume
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    // m, (base, base, length along its axis)
  ObjectShapeGuess shape = ObjectShapeGuess::kUnknown;
  double yaw = 0.0;                                  // rad
  bool standing = true;
};

struct TableReport {
  std::string id;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double height = 0.0;  // m, of the top
  TableKind kind = TableKind::kUnknown;
  double confidence = 0.0;  // 0..1
  std::string reason;       // the deciding cue, in words
  std::vector<ObservedObjectReport> objects;
};

// A transfer between two tables of the last identification (TableReport::id).
struct TransferRequest {
  std::string source_table_id;
  std::string target_table_id;
};

// The outcome for one object of the source table, in pick order.
struct ObjectTransferReport {
  int index = 0;         // 1-based, in the order the objects were picked
  // Set down on the target table: the verifying scan sees it within verify_distance of its
  // spot, in any posture (an object picked lying is stood up where the arm can, else set
  // down lying; one set down lying that rolled off its spot counts when the scan sees it
  // lying within half the spot spacing, nearer this spot than any other of the transfer's,
  // and the reason says how far it rolled).
  bool moved = false;
  std::string reason;    // why not, when !moved; how, when moved but not standing
  int attempts = 0;      // grasp attempts
  // Where the autonomy set it down, in the map frame (from its own pose estimate and scans;
  // no ground truth): m, the spot chosen and the table top's height. Set exactly when the
  // arm let go of it over that spot on the target table.
  std::optional<Eigen::Vector3d> spot;
  // The verifying scan's estimate of the object nearest the spot within half the spot
  // spacing (7 cm by default; moved needs it within verify_distance, 4 cm): centre, size,
  // shape, posture. Empty when that scan saw none there.
  std::optional<ObservedObjectReport> seen;
  // Moved, and the verifying scan sees it standing at its spot, and no later scan of the
  // target sees it fallen over there.
  bool standing = false;
};

// Where a transfer is: object `item` of `item_count` (1-based; 0 before the first), and the
// grasp attempts on it so far.
struct TransferProgress {
  int item = 0;
  int item_count = 0;
  int attempts = 0;
  std::string setback;  // why the last step on the current object did not work; empty if none
};

class Autonomy {
 public:
  explicit Autonomy(LocalizationMode mode);
  // With tuning options as JSON (see server/autonomy/README.md, AutonomyOptions); absent
  // fields keep their defaults. Throws std::invalid_argument on a malformed document.
  Autonomy(LocalizationMode mode, const std::string& options_json);
  ~Autonomy();
  Autonomy(const Autonomy&) = delete;
  Autonomy& operator=(const Autonomy&) = delete;

  // Updates localization and the map from one tick's sensors.
  void Observe(const SensorFrame& sensors);
  // Returns the active behaviour's commands for this tick (zero velocity when idle).
  CommandFrame Act(const SensorFrame& sensors);

  // The current pose estimate.
  const PoseEstimate& pose() const;
  // A copy of the map and plan; cheap to call at a few Hz.
  MapView map() const;
  // The map's version; it grows whenever the map changes.
  uint64_t map_version() const;

  // Starts exploring until no reachable frontier is left.
  void StartExplore(const ExploreOptions& options);
  // Starts identifying the tables on the current map (see
  // missions/identify_tables_behavior.h).
  void StartIdentifyTables();
  // The tables of the last identification (empty before one finished). With SLAM each
  // table (and the objects seen on it) hangs on the pose-graph node it was seen beside
  // and moves with it when optimisations move the trajectory, as the map does.
  const std::vector<TableReport>& tables() const;
  // Starts moving every object of the source table onto the target table (see
  // missions/transfer_objects_behavior.h). Both ids must name tables(); the behaviour fails
  // with a reason otherwise.
  void StartTransferObjects(const TransferRequest& request);
  // The per-object outcomes of the active (or last) transfer.
  const std::vector<ObjectTransferReport>& transfers() const;
  // The active (or last) transfer's position in its object list.
  TransferProgress transfer_progress() const;
  // True once an exploration finished with no reachable frontier left.
  bool explored() const;
  // Stops the active behaviour at once; the next Act() commands zero velocity.
  void Cancel();
  // The active (or last) behaviour's status.
  const BehaviorStatus& status() const;

  // Compute time of the last Observe()+Act() pair, ms of wall time.
  double last_tick_ms() const;
  // Whether the last Observe() optimised the SLAM pose graph (modes NONE, GPS_PERIODIC).
  bool last_tick_optimized() const;
  // The optimised SLAM trajectory, (time, (x, y, yaw)) in the map frame, one per pose-graph
  // node; empty in GPS_ALWAYS.
  std::vector<std::pair<double, Eigen::Vector3d>> trajectory() const;

  // Wall time (ms) of every global plan of the current (or last) behaviour.
  const std::vector<double>& planning_times_ms() const;
  // The map frame's pose in the world frame, when GPS gave it at the first Observe
  // (for evaluation against ground truth).
  std::optional<Eigen::Vector3d> map_in_world() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace youbot::autonomy

#endif  // YOUBOT_SERVER_AUTONOMY_AUTONOMY_H_
