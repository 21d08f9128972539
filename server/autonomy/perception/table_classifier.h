// Table classification (EMPTY / EASY / HARD) and the whole look-at-a-table pipeline.
//
// Classification measure (README.md has the reasoning):
//   EMPTY  no cluster of at least min_object_points above the table top.
//   HARD   any of: a cluster that is not one object (touching or packed objects merge into
//          one cluster), a gap below touch_gap between two objects' model footprints, a
//          lying object, an object tilted more than tilt_threshold.
//   EASY   objects, none of the above.
// Each cue gives a soft score in 0..1 (a logistic in its margin to the threshold); the
// hard score is the largest. The confidence is how far the deciding score is from 0.5,
// scaled by how clearly the objects are there at all. Model footprints (not the raw
// visible points) make the gap independent of which faces the sensor saw.
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_CLASSIFIER_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_CLASSIFIER_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/perception/clustering.h"
#include "server/autonomy/perception/depth_cloud.h"
#include "server/autonomy/perception/object_estimator.h"
#include "server/autonomy/perception/table_top.h"

namespace youbot::autonomy::perception {

enum class TableKind { kUnknown, kEmpty, kEasy, kHard };
const char* ToString(TableKind kind);

struct TableClassifierOptions {
  int min_object_points = 15;     // smaller clusters are noise
  double touch_gap = 0.02;        // m; footprints closer than this touch (EASY gaps are >= 0.08)
  double gap_softness = 0.005;    // m, logistic scale of the gap cue
  double tilt_threshold = 0.26;   // rad (15 deg)
  double tilt_softness = 0.05;    // rad
  double merge_softness = 0.01;   // m of footprint excess for the merged-cluster cue
};

struct TableEvidence {
  int clusters = 0;
  int objects = 0;
  int object_points = 0;
  int merged_clusters = 0;
  int lying = 0;
  int tilted = 0;
  double min_gap = 1e9;   // m between model footprints
  double gap_score = 0.0;
  double merge_score = 0.0;
  double posture_score = 0.0;
  double hard_score = 0.0;
};

struct TableClassification {
  TableKind kind = TableKind::kUnknown;
  double confidence = 0.0;
  TableEvidence evidence;
  std::string reason;  // the deciding cue, in words
};

// Classifies from the objects found on a table (SegmentCluster results, all clusters).
TableClassification ClassifyTable(const std::vector<ObjectEstimate>& objects, int clusters, int merged_clusters,
                                  const TableClassifierOptions& options = {},
                                  const ObjectModelOptions& model = {});

struct TableAnalysisOptions {
  TableTopOptions table;
  ClusterOptions cluster;
  ObjectModelOptions object;
  TableClassifierOptions classify;
  double min_above_top = 0.008;   // m, object points start this far above the top
  double max_above_top = 0.16;    // m
  double edge_margin = 0.005;     // m beyond the table radius still counted as on it
  int fragment_points = 40;       // estimates this small may be parts of a neighbour
};

struct TableAnalysis {
  bool ok = false;
  std::string failure;
  TableTopEstimate table;
  std::vector<ObjectEstimate> objects;  // map frame, indices refer to `object_points`
  std::vector<Eigen::Vector3d> object_points;
  TableClassification classification;
  double cluster_tolerance = 0.0;
};

// Table top, refined circle, objects and class from a stitched cloud and a prior centre
// (e.g. the Hough candidate).
TableAnalysis AnalyzeTable(const MapCloud& cloud, const Eigen::Vector2d& prior_center,
                           const TableAnalysisOptions& options = {});

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_TABLE_CLASSIFIER_H_
