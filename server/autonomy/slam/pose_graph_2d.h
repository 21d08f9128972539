// PoseGraph2D: global SLAM, as Cartographer's mapping/internal/2d/pose_graph_2d.h (Hess
// et al. 2016, section V).
//
// Nodes are the scans that local SLAM inserted, submaps are the local grids; both get a
// global pose. Constraints:
//   - intra-submap: each node in the (two) submaps it was inserted into, from local SLAM;
//   - local SLAM: consecutive nodes, the relative local pose;
//   - odometry: consecutive nodes, the relative wheel-odometry pose (when given);
//   - loop closures (inter-submap): a node matched against an older finished submap by
//     branch and bound (ConstraintBuilder2D), checked against the drift plausible since
//     the node was last tied to the graph (LoopClosureGate2D), under a robust loss;
//   - absolute priors: a position (e.g. a GPS fix) or a yaw (compass) on a node.
// When a node arrives: it is linked to its submaps and its predecessor; searches are
// queued for it against every finished submap, and, when a submap has just finished,
// for every older node against that submap (first in, first out, but with
// new_node_searches_first the new node's own searches go to the front); at most
// max_searches_per_node queued searches then run (and max_searches_per_scan on a scan
// that adds no node). Every optimize_every_n_nodes nodes (or after a loop closure, or
// a position prior) the whole graph is optimised (OptimizationProblem2D) and nodes
// added later are placed with the resulting local-to-global transform.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_POSE_GRAPH_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_POSE_GRAPH_2D_H_

#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "server/autonomy/slam/constraint_builder_2d.h"
#include "server/autonomy/slam/local_trajectory_builder_2d.h"
#include "server/autonomy/slam/loop_closure_gate_2d.h"
#include "server/autonomy/slam/optimization_problem_2d.h"
#include "server/autonomy/slam/rigid2d.h"
#include "server/autonomy/slam/submap_2d.h"

namespace youbot::autonomy::slam {

struct PoseGraphOptions {
  bool loop_closure_enabled = true;
  int optimize_every_n_nodes = 90;
  // Also optimise once this many loop closures are new (0 = only every n nodes), but not
  // more often than every min_nodes_between_optimizations nodes.
  int optimize_after_loop_closures = 1;
  int min_nodes_between_optimizations = 10;
  bool optimize_on_position_prior = true;
  // Queued loop-closure searches run per added node (0 = all, at once).
  int max_searches_per_node = 4;
  // The new node's own searches (against the finished submaps) go to the front of the
  // queue instead of behind the backlog (old nodes against a just-finished submap, a few
  // hundred at a time), so a revisit closes while the robot is there.
  bool new_node_searches_first = false;
  // Queued searches run on a scan that adds no node (Slam2D::AddScan; 0 = none). Nodes
  // come every 0.2 m or 3 deg, scans at 20 Hz: this spreads the backlog over the ticks
  // between nodes instead of letting it grow.
  int max_searches_per_scan = 0;
  // The gate's distance d (LoopClosureGate2D) as the shortest path through the graph
  // (PathDistanceThroughClosures): along the trajectory, with each closure an
  // optimisation used as a shortcut between its node and its submap. Off: the path to the
  // submap's nodes or to the nearest such closure's node, whichever is shorter, which
  // undercounts the drift of a long loop whose end is tied to a recent submap only.
  bool gate_distance_through_graph = false;
  // Narrow each search's window to the correction the gate would let through from it
  // (floor + rate x d, translation and rotation): a wider one can only find what the gate
  // rejects. Searches of short loops get cheap, long loops keep the full window.
  bool gate_bounds_search_window = false;
  ConstraintBuilderOptions constraint_builder;
  LoopClosureGateOptions loop_closure_gate;
  OptimizationOptions optimization;
  // Weights are 1 / sigma (1/m for translations, 1/rad for rotations).
  double matcher_translation_weight = 50.0;    // intra-submap
  double matcher_rotation_weight = 100.0;
  double local_slam_translation_weight = 100.0;  // consecutive nodes, local SLAM
  double local_slam_rotation_weight = 200.0;
  double odometry_translation_weight = 10.0;   // consecutive nodes, wheel odometry (0 = off)
  double odometry_rotation_weight = 20.0;
  double loop_closure_translation_weight = 50.0;
  double loop_closure_rotation_weight = 100.0;
  RobustLoss loop_closure_loss = RobustLoss::kHuber;
  double loop_closure_loss_scale = 2.0;  // in sigmas
};

struct PoseGraphNode {
  double time = 0.0;
  Rigid2d local_pose;
  Rigid2d global_pose;
  std::optional<Rigid2d> odometry;
  double distance = 0.0;  // m of local SLAM trajectory from the first node
  std::shared_ptr<const RangeData> range_data;            // tracking frame
  std::shared_ptr<const PointCloud> loop_closure_points;  // tracking frame
};

struct PoseGraphSubmap {
  std::shared_ptr<const Submap2D> submap;
  Rigid2d global_pose;
  int first_node = -1;  // nodes inserted into it are first_node..last_node
  int last_node = -1;
  bool finished = false;
};

struct PoseGraphConstraint {
  enum class Tag { kIntraSubmap, kInterSubmap };
  int submap_id = 0;
  int node_id = 0;
  Rigid2d relative_pose;  // node in the submap frame
  double translation_weight = 1.0;
  double rotation_weight = 1.0;
  Tag tag = Tag::kIntraSubmap;
  float score = 0.0f;
};

struct PoseGraphStatistics {
  int num_nodes = 0;
  int num_submaps = 0;
  int num_loop_closures = 0;
  int num_searches = 0;
  int num_rejected_free_space = 0;  // matches above min_score that failed the free-space check
  int num_rejected_degenerate = 0;   // ... that passed it but were degenerate in translation
  int num_precomputations = 0;   // branch-and-bound grid stacks built (cache misses)
  double precomputation_ms = 0.0;
  double search_ms = 0.0;        // in the matcher, precomputation excluded
  LoopClosureGateStatistics loop_closure_gate;
  int num_optimizations = 0;
  size_t pending_searches = 0;
  OptimizationSummary last_optimization;
  double total_optimization_ms = 0.0;
  double max_optimization_ms = 0.0;
};

// The drift distance of PoseGraphOptions::gate_distance_through_graph: the shortest
// path (m along the trajectory) from node_id to any node of submap_id, where a closure
// (node a, submap s) joins a to both ends of s at half the path length of s each.
// node_distance[i] is node i's distance along the trajectory; submap_nodes[s] the first
// and last node of s. Paths longer than max_distance are not followed (it is returned).
using ClosureJumps = std::vector<std::vector<std::pair<int, double>>>;  // per node: (node, m)
void AddClosureJumps(const std::vector<double>& node_distance, const std::pair<int, int>& submap_nodes, int node_id,
                     ClosureJumps* jumps);
double PathDistanceThroughClosures(const std::vector<double>& node_distance,
                                   const std::vector<std::pair<int, int>>& submap_nodes, const ClosureJumps& jumps,
                                   int node_id, int submap_id,
                                   double max_distance = std::numeric_limits<double>::infinity());
double PathDistanceThroughClosures(const std::vector<double>& node_distance,
                                   const std::vector<std::pair<int, int>>& submap_nodes,
                                   const std::vector<std::pair<int, int>>& closures, int node_id, int submap_id);

class PoseGraph2D {
 public:
  explicit PoseGraph2D(const PoseGraphOptions& options = {},
                       const Rigid2d& initial_local_to_global = Rigid2d::Identity());

  // Adds the node of an inserted local matching result; odometry is the wheel odometry
  // pose at its time, when known. Does the bounded loop-closure work and optimises when
  // due. Returns the node id.
  int AddNode(const LocalMatchingResult& result, const std::optional<Rigid2d>& odometry);

  // Absolute priors on a node, in the global frame.
  void AddPositionPrior(int node_id, const Eigen::Vector2d& position, double sigma);
  void AddYawPrior(int node_id, double yaw, double sigma);

  // Optimises the whole graph now.
  void RunOptimization();
  // Runs every queued search, then optimises (end of a run, or when idle).
  void RunFinalOptimization();
  // The work of a scan that added no node: up to max_searches_per_scan queued searches.
  void AddScanWithoutNode();

  // Maps local poses to global ones, from the last optimisation.
  const Rigid2d& local_to_global() const { return local_to_global_; }
  const std::vector<PoseGraphNode>& nodes() const { return nodes_; }
  const std::vector<PoseGraphSubmap>& submaps() const { return submaps_; }
  const std::vector<PoseGraphConstraint>& constraints() const { return constraints_; }
  const PoseGraphStatistics& statistics() const { return statistics_; }
  // The distance d of LoopClosureGate2D for a (node, submap) pair.
  double DistanceSinceConstraint(int node_id, int submap_id) const;
  // Whether the last AddNode (or prior) ran an optimisation.
  bool optimized_last_call() const { return optimized_last_call_; }

 private:
  struct PositionPrior {
    int node_id;
    Eigen::Vector2d position;
    double sigma;
  };
  struct YawPrior {
    int node_id;
    double yaw;
    double sigma;
  };
  struct Search {
    int node_id;
    int submap_id;
  };

  int SubmapIdFor(const std::shared_ptr<const Submap2D>& submap);
  // Runs queued searches until `budget` matcher runs were made (0 = all).
  void RunSearches(int budget);
  void ComputeConstraint(int node_id, int submap_id);
  void AddLoopClosure(const LoopClosureCandidate& candidate);

  PoseGraphOptions options_;
  ConstraintBuilder2D constraint_builder_;
  OptimizationProblem2D optimization_problem_;
  LoopClosureGate2D gate_;
  Rigid2d local_to_global_;
  std::vector<PoseGraphNode> nodes_;
  std::vector<PoseGraphSubmap> submaps_;
  std::vector<FixedRatioSampler> samplers_;  // per submap
  std::vector<PoseGraphConstraint> constraints_;
  std::vector<int> anchored_nodes_;  // sorted: nodes of closures that an optimisation used
  size_t constraints_at_last_optimization_ = 0;
  std::vector<double> node_distances_;  // nodes_[i].distance
  ClosureJumps closure_jumps_;          // of the closures an optimisation used
  double DistanceThroughGraph(int node_id, int submap_id) const;
  std::vector<PositionPrior> position_priors_;
  std::vector<YawPrior> yaw_priors_;
  std::deque<Search> pending_;  // FIFO; the new node's own searches in front with new_node_searches_first
  int nodes_since_optimization_ = 0;
  int loop_closures_since_optimization_ = 0;
  bool optimized_last_call_ = false;
  PoseGraphStatistics statistics_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_POSE_GRAPH_2D_H_
