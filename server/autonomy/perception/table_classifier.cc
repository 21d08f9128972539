#include "server/autonomy/perception/table_classifier.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace youbot::autonomy::perception {
namespace {

double Logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// A sparse view can split one object: rows on a top face seen at a grazing angle lie
// farther from the front faces than the cluster tolerance. A small object estimate that
// touches a bigger one is merged into it when the union is still one object in the same
// posture.
void AbsorbFragments(std::span<const Eigen::Vector3d> points, std::span<const Eigen::Vector3d> views,
                     double table_height, const TableAnalysisOptions& o, std::vector<ObjectEstimate>* objects) {
  bool changed = true;
  while (changed) {
    changed = false;
    std::vector<size_t> order(objects->size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return (*objects)[a].points < (*objects)[b].points; });
    for (size_t fi : order) {
      const ObjectEstimate& frag = (*objects)[fi];
      if (frag.points > o.fragment_points) continue;
      for (size_t j = 0; j < objects->size() && !changed; ++j) {
        const ObjectEstimate& big = (*objects)[j];
        if (j == fi || big.points < frag.points) continue;
        if (FootprintGap(frag, big, o.object) > o.object.base_size / 2) continue;
        std::vector<int> uni = big.indices;
        uni.insert(uni.end(), frag.indices.begin(), frag.indices.end());
        std::sort(uni.begin(), uni.end());
        ObjectEstimate merged = EstimateObject(points, uni, table_height, views, o.object);
        if (!merged.single || merged.posture != big.posture) continue;
        merged.from_merged = big.from_merged;
        (*objects)[j] = std::move(merged);
        objects->erase(objects->begin() + static_cast<std::ptrdiff_t>(fi));
        changed = true;
      }
      if (changed) break;
    }
  }
}

}  // namespace

const char* ToString(TableKind kind) {
  switch (kind) {
    case TableKind::kEmpty:
      return "empty";
    case TableKind::kEasy:
      return "easy";
    case TableKind::kHard:
      return "hard";
    default:
      return "unknown";
  }
}

TableClassification ClassifyTable(const std::vector<ObjectEstimate>& objects, int clusters, int merged_clusters,
                                  const TableClassifierOptions& o, const ObjectModelOptions& model) {
  TableClassification c;
  TableEvidence& ev = c.evidence;
  ev.clusters = clusters;
  ev.merged_clusters = merged_clusters;
  int largest = 0;
  for (const ObjectEstimate& e : objects) {
    ev.object_points += e.points;
    largest = std::max(largest, e.points);
  }
  ev.objects = static_cast<int>(objects.size());
  if (objects.empty()) {
    c.kind = TableKind::kEmpty;
    c.confidence = 1.0;
    c.reason = "no object points above the table top";
    return c;
  }
  // Cue 1: clusters holding several objects. Scored by how far the worst footprint
  // exceeds what one object can cover.
  double merge = merged_clusters > 0 ? 0.95 : 0.0;
  // Cue 2: gaps between model footprints.
  for (size_t i = 0; i < objects.size(); ++i) {
    for (size_t j = i + 1; j < objects.size(); ++j) {
      ev.min_gap = std::min(ev.min_gap, FootprintGap(objects[i], objects[j], model));
    }
  }
  ev.gap_score = objects.size() > 1 ? Logistic((o.touch_gap - ev.min_gap) / o.gap_softness) : 0.0;
  // Cue 3: posture.
  double posture = 0.0;
  for (const ObjectEstimate& e : objects) {
    if (e.posture == ObjectPosture::kLying) {
      ++ev.lying;
      posture = std::max(posture, 0.95);
    } else if (e.posture == ObjectPosture::kTilted) {
      ++ev.tilted;
      posture = std::max(posture, Logistic((e.tilt - o.tilt_threshold) / o.tilt_softness));
    }
  }
  for (const ObjectEstimate& e : objects) {
    if (!e.from_merged && !e.single) merge = std::max(merge, 0.9);
  }
  ev.merge_score = merge;
  ev.posture_score = posture;
  ev.hard_score = std::max({ev.gap_score, merge, posture});
  const bool hard = ev.hard_score >= 0.5;
  c.kind = hard ? TableKind::kHard : TableKind::kEasy;
  // Objectness: a lone small cluster just above the noise floor is weak evidence.
  const double objectness = std::min(1.0, static_cast<double>(largest) / (3.0 * o.min_object_points));
  c.confidence = std::clamp(2.0 * std::abs(ev.hard_score - 0.5), 0.0, 1.0) * (0.5 + 0.5 * objectness);
  if (hard) {
    if (ev.hard_score == merge) {
      c.reason = "objects touching (a cluster holds more than one object)";
    } else if (ev.hard_score == ev.gap_score) {
      c.reason = "objects closer than the touch gap";
    } else {
      c.reason = ev.lying > 0 ? "an object is lying" : "an object is tilted";
    }
  } else {
    c.reason = "objects standing apart";
  }
  return c;
}

TableAnalysis AnalyzeTable(const MapCloud& cloud, const Eigen::Vector2d& prior, const TableAnalysisOptions& o) {
  TableAnalysis a;
  a.table = EstimateTableTop(cloud.points, prior, o.table);
  if (!a.table.ok) {
    a.failure = a.table.failure;
    return a;
  }
  const Eigen::Vector2d c = a.table.circle.center;
  const double h = a.table.top_height;
  std::vector<Eigen::Vector3d> views;
  bool views_known = true;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (p.z() < h + o.min_above_top || p.z() > h + o.max_above_top) continue;
    if ((p.head<2>() - c).norm() > a.table.circle.radius + o.edge_margin) continue;
    a.object_points.push_back(p);
    const int src = i < cloud.source.size() ? cloud.source[i] : -1;
    if (src >= 0 && src < static_cast<int>(cloud.viewpoints.size())) {
      views.push_back(cloud.viewpoints[static_cast<size_t>(src)]);
    } else {
      views_known = false;
      views.push_back(Eigen::Vector3d::Zero());
    }
  }
  if (!views_known) views.clear();
  a.cluster_tolerance = ClusterTolerance(a.object_points, o.cluster);
  const auto clusters = EuclideanClusters(a.object_points, a.cluster_tolerance, o.classify.min_object_points);
  int merged = 0;
  for (const auto& cl : clusters) {
    auto objs = SegmentCluster(a.object_points, cl, h, views, o.object);
    // A peel can leave part of an object behind and fit it again beside itself; a cluster
    // whose estimates merge back into one standing object holds one object.
    if (objs.size() > 1) MergeDuplicates(a.object_points, h, views, o.object, &objs);
    if (objs.size() > 1 || (objs.size() == 1 && objs[0].from_merged)) ++merged;
    for (auto& e : objs) {
      if (e.points >= o.object.min_points) a.objects.push_back(std::move(e));
    }
  }
  AbsorbFragments(a.object_points, views, h, o, &a.objects);
  MergeDuplicates(a.object_points, h, views, o.object, &a.objects);  // across clusters
  a.classification = ClassifyTable(a.objects, static_cast<int>(clusters.size()), merged, o.classify, o.object);
  a.ok = true;
  return a;
}

}  // namespace youbot::autonomy::perception
