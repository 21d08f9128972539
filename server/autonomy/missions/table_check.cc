#include "server/autonomy/missions/table_check.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "server/autonomy/perception/table_top.h"

namespace youbot::autonomy::missions {

int TableContradictions(const perception::MapCloud& cloud, const Eigen::Vector2d& center, double radius,
                        double top_height, const TableCheckOptions& o) {
  int n = 0;
  for (const Eigen::Vector3d& p : cloud.points) {
    const double d = (p.head<2>() - center).norm();
    if (p.z() < top_height - o.below_top) {
      n += d < radius - o.inside_margin ? 1 : 0;
    } else if (std::abs(p.z() - top_height) <= o.top_tolerance) {
      n += d > radius + o.outside_margin && d < radius + o.outside_band ? 1 : 0;
    }
  }
  return n;
}

TableRefit RefitTable(const perception::MapCloud& cloud, const Eigen::Vector2d& prior,
                      const perception::TableAnalysisOptions& analysis, const TableCheckOptions& o) {
  const double radius = analysis.table.nominal_radius;
  TableRefit r;
  r.analysis = perception::AnalyzeTable(cloud, prior, analysis);
  if (r.analysis.ok) {
    r.contradictions = r.first_contradictions =
        TableContradictions(cloud, r.analysis.table.circle.center, radius, r.analysis.table.top_height, o);
    if (r.contradictions <= o.max_contradictions) return r;
  }
  r.searched = true;
  // Table-top fits from priors on a grid around the first one; the one the scan contradicts
  // least (more outline points break ties).
  bool found = false;
  Eigen::Vector2d best_center = prior;
  int best_contradictions = 0;
  double best_score = 0.0;
  const int n = std::max(0, static_cast<int>(std::floor(o.search_radius / o.search_step + 1e-9)));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d offset(i * o.search_step, j * o.search_step);
      if (offset.norm() > o.search_radius + 1e-9) continue;
      const perception::TableTopEstimate e = perception::EstimateTableTop(cloud.points, prior + offset, analysis.table);
      if (!e.ok || (e.circle.center - prior).norm() > o.max_shift) continue;
      const int c = TableContradictions(cloud, e.circle.center, radius, e.top_height, o);
      const double score = c - 0.02 * (e.side_points + e.edge_points);
      if (!found || score < best_score) {
        found = true;
        best_score = score;
        best_contradictions = c;
        best_center = e.circle.center;
      }
    }
  }
  if (!found || (r.analysis.ok && best_contradictions >= r.first_contradictions)) return r;
  perception::TableAnalysis a = perception::AnalyzeTable(cloud, best_center, analysis);
  if (!a.ok) return r;
  const int c = TableContradictions(cloud, a.table.circle.center, radius, a.table.top_height, o);
  if (r.analysis.ok && c >= r.first_contradictions) return r;
  r.analysis = std::move(a);
  r.contradictions = c;
  return r;
}

SpotCheck CheckSpot(const perception::MapCloud& cloud, const Eigen::Vector2d& spot, double top_height,
                    bool table_consistent, const TableCheckOptions& o) {
  SpotCheck s;
  const int sectors = std::max(1, o.spot_sectors);
  std::vector<int> count(static_cast<size_t>(sectors), 0);
  for (const Eigen::Vector3d& p : cloud.points) {
    const Eigen::Vector2d v = p.head<2>() - spot;
    const double d = v.norm();
    if (p.z() < top_height - o.below_top) {
      s.low_points += d < o.spot_radius ? 1 : 0;
      continue;
    }
    if (d > o.spot_radius || std::abs(p.z() - top_height) > o.top_tolerance) continue;
    double t = (std::atan2(v.y(), v.x()) + std::numbers::pi) / (2 * std::numbers::pi);
    t -= std::floor(t);
    ++count[static_cast<size_t>(std::min(sectors - 1, static_cast<int>(t * sectors)))];
  }
  for (int c : count) s.empty_sectors += c < o.spot_min_points ? 1 : 0;
  s.seen = s.empty_sectors == 0;
  if (s.low_points > o.spot_max_low) {
    s.reason = "the scan sees below the table top within " +
               std::to_string(static_cast<int>(std::lround(100 * o.spot_radius))) + " cm of the spot (" +
               std::to_string(s.low_points) + " points)";
  } else if (!s.seen && !table_consistent) {
    s.reason = "the scan does not show the table top all round the spot (" + std::to_string(s.empty_sectors) + " of " +
               std::to_string(sectors) + " sectors empty) and contradicts the table circle";
  } else {
    s.ok = true;
  }
  return s;
}

}  // namespace youbot::autonomy::missions
