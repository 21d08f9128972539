#include "server/autonomy/slam/pose_graph_2d.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <limits>
#include <queue>
#include <utility>

namespace youbot::autonomy::slam {

PoseGraph2D::PoseGraph2D(const PoseGraphOptions& options, const Rigid2d& initial_local_to_global)
    : options_(options),
      constraint_builder_(options.constraint_builder),
      optimization_problem_(options.optimization),
      gate_(options.loop_closure_gate),
      local_to_global_(initial_local_to_global) {}

int PoseGraph2D::SubmapIdFor(const std::shared_ptr<const Submap2D>& submap) {
  for (int i = static_cast<int>(submaps_.size()) - 1; i >= 0 && i >= static_cast<int>(submaps_.size()) - 3; --i) {
    if (submaps_[i].submap == submap) return i;
  }
  PoseGraphSubmap slot;
  slot.submap = submap;
  slot.global_pose = local_to_global_ * submap->local_pose();
  submaps_.push_back(std::move(slot));
  samplers_.emplace_back(options_.constraint_builder.sampling_ratio);
  return static_cast<int>(submaps_.size()) - 1;
}

int PoseGraph2D::AddNode(const LocalMatchingResult& result, const std::optional<Rigid2d>& odometry) {
  optimized_last_call_ = false;
  const int node_id = static_cast<int>(nodes_.size());
  PoseGraphNode node;
  node.time = result.time;
  node.local_pose = result.local_pose;
  node.global_pose = local_to_global_ * result.local_pose;
  node.odometry = odometry;
  if (!nodes_.empty()) {
    node.distance = nodes_.back().distance +
                    (result.local_pose.translation() - nodes_.back().local_pose.translation()).norm();
  }
  node.range_data = result.range_data;
  if (result.matching_points) {
    node.loop_closure_points =
        std::make_shared<const PointCloud>(constraint_builder_.FilterPoints(*result.matching_points));
  } else {
    node.loop_closure_points = std::make_shared<const PointCloud>();
  }
  node_distances_.push_back(node.distance);
  nodes_.push_back(std::move(node));

  std::vector<int> newly_finished;
  for (const auto& submap : result.insertion_submaps) {
    const int submap_id = SubmapIdFor(submap);
    PoseGraphSubmap& slot = submaps_[submap_id];
    if (slot.first_node < 0) slot.first_node = node_id;
    slot.last_node = node_id;
    PoseGraphConstraint c;
    c.submap_id = submap_id;
    c.node_id = node_id;
    c.relative_pose = submap->local_pose().inverse() * result.local_pose;
    c.translation_weight = options_.matcher_translation_weight;
    c.rotation_weight = options_.matcher_rotation_weight;
    c.tag = PoseGraphConstraint::Tag::kIntraSubmap;
    constraints_.push_back(c);
    if (submap->finished() && !slot.finished) {
      slot.finished = true;
      newly_finished.push_back(submap_id);
    }
  }

  if (options_.loop_closure_enabled) {
    // Pushed to the front one at a time from the last submap, the new node's own searches
    // keep their submap order there.
    const bool front = options_.new_node_searches_first;
    const int num_submaps = static_cast<int>(submaps_.size());
    for (int k = 0; k < num_submaps; ++k) {
      const int s = front ? num_submaps - 1 - k : k;
      if (submaps_[s].finished && (node_id < submaps_[s].first_node || node_id > submaps_[s].last_node)) {
        if (front) {
          pending_.push_front({node_id, s});
        } else {
          pending_.push_back({node_id, s});
        }
      }
    }
    for (const int s : newly_finished) {
      for (int n = 0; n < node_id; ++n) {
        if (n < submaps_[s].first_node || n > submaps_[s].last_node) pending_.push_back({n, s});
      }
    }
  }

  ++nodes_since_optimization_;
  const bool due =
      nodes_since_optimization_ >= options_.optimize_every_n_nodes ||
      (options_.optimize_after_loop_closures > 0 &&
       loop_closures_since_optimization_ >= options_.optimize_after_loop_closures &&
       nodes_since_optimization_ >= options_.min_nodes_between_optimizations);
  if (due) {
    RunOptimization();
  } else {
    RunSearches(options_.max_searches_per_node);
  }
  statistics_.num_nodes = static_cast<int>(nodes_.size());
  statistics_.num_submaps = static_cast<int>(submaps_.size());
  statistics_.pending_searches = pending_.size();
  return node_id;
}

void PoseGraph2D::AddPositionPrior(int node_id, const Eigen::Vector2d& position, double sigma) {
  position_priors_.push_back({node_id, position, sigma});
  optimized_last_call_ = false;
  if (options_.optimize_on_position_prior) RunOptimization();
}

void PoseGraph2D::AddYawPrior(int node_id, double yaw, double sigma) {
  yaw_priors_.push_back({node_id, yaw, sigma});
}

void PoseGraph2D::AddScanWithoutNode() {
  optimized_last_call_ = false;
  if (options_.loop_closure_enabled && options_.max_searches_per_scan > 0 && !pending_.empty()) {
    RunSearches(options_.max_searches_per_scan);
  }
}

void PoseGraph2D::RunSearches(int budget) {
  int runs = 0;
  while (!pending_.empty() && (budget <= 0 || runs < budget)) {
    const Search search = pending_.front();
    pending_.pop_front();
    const int before = constraint_builder_.num_searches();
    ComputeConstraint(search.node_id, search.submap_id);
    runs += constraint_builder_.num_searches() - before;
  }
  statistics_.num_searches = constraint_builder_.num_searches();
  statistics_.num_rejected_free_space = constraint_builder_.num_rejected_free_space();
  statistics_.num_rejected_degenerate = constraint_builder_.num_rejected_degenerate();
  statistics_.num_precomputations = constraint_builder_.num_precomputations();
  statistics_.precomputation_ms = constraint_builder_.precomputation_ms();
  statistics_.search_ms = constraint_builder_.search_ms();
  statistics_.pending_searches = pending_.size();
}

void PoseGraph2D::ComputeConstraint(int node_id, int submap_id) {
  const PoseGraphSubmap& slot = submaps_[submap_id];
  if (!slot.finished || (node_id >= slot.first_node && node_id <= slot.last_node)) return;
  const PoseGraphNode& node = nodes_[node_id];
  const Rigid2d initial = slot.global_pose.inverse() * node.global_pose;
  if (initial.translation().norm() > options_.constraint_builder.max_constraint_distance) return;
  if (!samplers_[submap_id].Pulse()) return;
  const bool narrow = options_.gate_bounds_search_window && options_.loop_closure_gate.enabled;
  const double distance_before = narrow ? DistanceSinceConstraint(node_id, submap_id) : 0.0;
  const std::optional<LoopClosureMatch> match = constraint_builder_.Match(
      submap_id, *slot.submap, *node.loop_closure_points, initial,
      narrow ? gate_.TranslationBound(distance_before) : std::numeric_limits<double>::infinity(),
      narrow ? gate_.RotationBound(distance_before) : std::numeric_limits<double>::infinity());
  if (!match) return;
  LoopClosureCandidate candidate;
  candidate.node_id = node_id;
  candidate.submap_id = submap_id;
  candidate.score = match->score;
  candidate.relative_pose = match->relative_pose;
  const Rigid2d implied = slot.global_pose * match->relative_pose;
  candidate.correction = Rigid2d(implied.translation() - node.global_pose.translation(),
                                 implied.rotation() - node.global_pose.rotation());
  candidate.distance = narrow ? distance_before : DistanceSinceConstraint(node_id, submap_id);
  for (const LoopClosureCandidate& accepted : gate_.Check(candidate)) AddLoopClosure(accepted);
  statistics_.loop_closure_gate = gate_.statistics();
}

double PoseGraph2D::DistanceSinceConstraint(int node_id, int submap_id) const {
  if (options_.gate_distance_through_graph) return DistanceThroughGraph(node_id, submap_id);
  const PoseGraphSubmap& slot = submaps_[submap_id];
  const double at = nodes_[node_id].distance;
  double d = 0.0;
  if (node_id < slot.first_node) d = nodes_[slot.first_node].distance - at;
  if (node_id > slot.last_node) d = at - nodes_[slot.last_node].distance;
  // The anchored node nearest along the path.
  const auto it = std::lower_bound(anchored_nodes_.begin(), anchored_nodes_.end(), node_id);
  if (it != anchored_nodes_.end()) d = std::min(d, nodes_[*it].distance - at);
  if (it != anchored_nodes_.begin()) d = std::min(d, at - nodes_[*std::prev(it)].distance);
  return std::max(0.0, d);
}

void AddClosureJumps(const std::vector<double>& node_distance, const std::pair<int, int>& submap_nodes, int node_id,
                     ClosureJumps* jumps) {
  const auto [first, last] = submap_nodes;
  const double half = 0.5 * std::abs(node_distance[last] - node_distance[first]);
  const int needed = std::max({node_id, first, last}) + 1;
  if (static_cast<int>(jumps->size()) < needed) jumps->resize(needed);
  for (const int end : {first, last}) {
    (*jumps)[node_id].push_back({end, half});
    (*jumps)[end].push_back({node_id, half});
  }
}

double PathDistanceThroughClosures(const std::vector<double>& node_distance,
                                   const std::vector<std::pair<int, int>>& submap_nodes, const ClosureJumps& jumps,
                                   int node_id, int submap_id, double max_distance) {
  const int num_nodes = static_cast<int>(node_distance.size());
  const auto [target_first, target_last] = submap_nodes[submap_id];
  // Dijkstra over the nodes; a closure (a, s) joins a to both ends of s at half s's path
  // length each, so that it never shortens the path along s itself.
  std::vector<double> best(num_nodes, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  best[node_id] = 0.0;
  queue.push({0.0, node_id});
  auto relax = [&](int v, double d) {
    if (d < best[v] && d <= max_distance) {
      best[v] = d;
      queue.push({d, v});
    }
  };
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > best[v]) continue;
    if (v >= target_first && v <= target_last) return d;
    if (v > 0) relax(v - 1, d + std::abs(node_distance[v] - node_distance[v - 1]));
    if (v + 1 < num_nodes) relax(v + 1, d + std::abs(node_distance[v + 1] - node_distance[v]));
    if (v < static_cast<int>(jumps.size())) {
      for (const auto& [w, length] : jumps[v]) relax(w, d + length);
    }
  }
  return max_distance;
}

double PathDistanceThroughClosures(const std::vector<double>& node_distance,
                                   const std::vector<std::pair<int, int>>& submap_nodes,
                                   const std::vector<std::pair<int, int>>& closures, int node_id, int submap_id) {
  ClosureJumps jumps(node_distance.size());
  for (const auto& [a, s] : closures) AddClosureJumps(node_distance, submap_nodes[s], a, &jumps);
  return PathDistanceThroughClosures(node_distance, submap_nodes, jumps, node_id, submap_id);
}

double PoseGraph2D::DistanceThroughGraph(int node_id, int submap_id) const {
  std::vector<std::pair<int, int>> submap_nodes;
  submap_nodes.reserve(submaps_.size());
  for (const PoseGraphSubmap& s : submaps_) submap_nodes.push_back({s.first_node, s.last_node});
  // With the window narrowed to the gate's bound: past the distance at which even half
  // the bound holds the whole window, a longer path changes neither the window nor the
  // gate's decision for a match found in it.
  double max_distance = std::numeric_limits<double>::infinity();
  if (options_.gate_bounds_search_window && options_.loop_closure_gate.enabled) {
    const LoopClosureGateOptions& g = options_.loop_closure_gate;
    const FastCorrelativeScanMatcherOptions& w = options_.constraint_builder.fast_correlative_scan_matcher;
    if (g.large_correction > 0.0 && g.translation_rate > 0.0 && g.rotation_rate > 0.0) {
      max_distance = std::max(
          {0.0, (w.linear_search_window / g.large_correction - g.translation_floor) / g.translation_rate,
           (w.angular_search_window / g.large_correction - g.rotation_floor) / g.rotation_rate});
    }
  }
  return PathDistanceThroughClosures(node_distances_, submap_nodes, closure_jumps_, node_id, submap_id,
                                     max_distance);
}

void PoseGraph2D::AddLoopClosure(const LoopClosureCandidate& candidate) {
  PoseGraphConstraint c;
  c.submap_id = candidate.submap_id;
  c.node_id = candidate.node_id;
  c.relative_pose = candidate.relative_pose;
  c.translation_weight = options_.loop_closure_translation_weight;
  c.rotation_weight = options_.loop_closure_rotation_weight;
  c.tag = PoseGraphConstraint::Tag::kInterSubmap;
  c.score = candidate.score;
  constraints_.push_back(c);
  ++loop_closures_since_optimization_;
  ++statistics_.num_loop_closures;
}

void PoseGraph2D::RunOptimization() {
  const int num_submaps = static_cast<int>(submaps_.size());
  const int num_nodes = static_cast<int>(nodes_.size());
  if (num_nodes == 0) return;
  std::vector<Eigen::Vector3d> poses;
  poses.reserve(num_submaps + num_nodes);
  for (const auto& s : submaps_) poses.push_back(s.global_pose.ToVector());
  for (const auto& n : nodes_) poses.push_back(n.global_pose.ToVector());
  std::vector<bool> fixed(poses.size(), false);
  if (position_priors_.empty()) fixed[0] = true;  // the gauge: the first submap (or node)

  std::vector<RelativePoseFactor> relative;
  relative.reserve(constraints_.size() + 2 * num_nodes);
  for (const PoseGraphConstraint& c : constraints_) {
    RelativePoseFactor f;
    f.from = c.submap_id;
    f.to = num_submaps + c.node_id;
    f.measurement = c.relative_pose;
    f.translation_weight = c.translation_weight;
    f.rotation_weight = c.rotation_weight;
    if (c.tag == PoseGraphConstraint::Tag::kInterSubmap) {
      f.loss = options_.loop_closure_loss;
      f.loss_scale = options_.loop_closure_loss_scale;
    }
    relative.push_back(f);
  }
  for (int i = 1; i < num_nodes; ++i) {
    const PoseGraphNode& a = nodes_[i - 1];
    const PoseGraphNode& b = nodes_[i];
    RelativePoseFactor f;
    f.from = num_submaps + i - 1;
    f.to = num_submaps + i;
    if (options_.local_slam_translation_weight > 0.0) {
      f.measurement = a.local_pose.inverse() * b.local_pose;
      f.translation_weight = options_.local_slam_translation_weight;
      f.rotation_weight = options_.local_slam_rotation_weight;
      relative.push_back(f);
    }
    if (options_.odometry_translation_weight > 0.0 && a.odometry && b.odometry) {
      f.measurement = a.odometry->inverse() * (*b.odometry);
      f.translation_weight = options_.odometry_translation_weight;
      f.rotation_weight = options_.odometry_rotation_weight;
      relative.push_back(f);
    }
  }
  std::vector<PositionPriorFactor> positions;
  for (const PositionPrior& p : position_priors_) {
    positions.push_back({num_submaps + p.node_id, p.position, 1.0 / p.sigma, RobustLoss::kNone, 1.0});
  }
  std::vector<YawPriorFactor> yaws;
  for (const YawPrior& p : yaw_priors_) yaws.push_back({num_submaps + p.node_id, p.yaw, 1.0 / p.sigma});

  const OptimizationSummary summary = optimization_problem_.Solve(&poses, fixed, relative, positions, yaws);
  for (int s = 0; s < num_submaps; ++s) submaps_[s].global_pose = Rigid2d::FromVector(poses[s]);
  for (int n = 0; n < num_nodes; ++n) nodes_[n].global_pose = Rigid2d::FromVector(poses[num_submaps + n]);
  local_to_global_ = nodes_.back().global_pose * nodes_.back().local_pose.inverse();

  // The nodes of the closures this optimisation used are tied to the graph now.
  for (const PoseGraphConstraint& c : constraints_) {
    if (c.tag == PoseGraphConstraint::Tag::kInterSubmap) anchored_nodes_.push_back(c.node_id);
  }
  for (size_t i = constraints_at_last_optimization_; i < constraints_.size(); ++i) {
    const PoseGraphConstraint& c = constraints_[i];
    if (c.tag != PoseGraphConstraint::Tag::kInterSubmap) continue;
    const PoseGraphSubmap& s = submaps_[c.submap_id];
    AddClosureJumps(node_distances_, {s.first_node, s.last_node}, c.node_id, &closure_jumps_);
  }
  constraints_at_last_optimization_ = constraints_.size();
  std::sort(anchored_nodes_.begin(), anchored_nodes_.end());
  anchored_nodes_.erase(std::unique(anchored_nodes_.begin(), anchored_nodes_.end()), anchored_nodes_.end());

  nodes_since_optimization_ = 0;
  loop_closures_since_optimization_ = 0;
  optimized_last_call_ = true;
  statistics_.last_optimization = summary;
  ++statistics_.num_optimizations;
  statistics_.total_optimization_ms += summary.wall_ms;
  statistics_.max_optimization_ms = std::max(statistics_.max_optimization_ms, summary.wall_ms);
}

void PoseGraph2D::RunFinalOptimization() {
  RunSearches(0);
  RunOptimization();
}

}  // namespace youbot::autonomy::slam
