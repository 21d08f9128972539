#include "server/autonomy/slam/slam_options.h"

#include <fstream>
#include <set>
#include <stdexcept>
#include <type_traits>

namespace youbot::autonomy::slam {
namespace {

using nlohmann::json;

// One list of fields per options struct, shared by the reader and the writer.
template <typename V> void Fields(V& v, RangeDataOptions& o) {
  v("min_range", o.min_range);
  v("max_range", o.max_range);
  v("missing_data_ray_length", o.missing_data_ray_length);
}
template <typename V> void Fields(V& v, AdaptiveVoxelFilterOptions& o) {
  v("max_length", o.max_length);
  v("min_num_points", o.min_num_points);
  v("max_range", o.max_range);
}
template <typename V> void Fields(V& v, RealTimeCorrelativeScanMatcherOptions& o) {
  v("linear_search_window", o.linear_search_window);
  v("angular_search_window", o.angular_search_window);
  v("translation_delta_cost_weight", o.translation_delta_cost_weight);
  v("rotation_delta_cost_weight", o.rotation_delta_cost_weight);
  v("max_range_for_angular_step", o.max_range_for_angular_step);
}
template <typename V> void Fields(V& v, GaussNewtonScanMatcherOptions& o) {
  v("occupied_space_weight", o.occupied_space_weight);
  v("translation_weight", o.translation_weight);
  v("rotation_weight", o.rotation_weight);
  v("max_iterations", o.max_iterations);
  v("parameter_tolerance", o.parameter_tolerance);
}
template <typename V> void Fields(V& v, MotionFilterOptions& o) {
  v("max_time_seconds", o.max_time_seconds);
  v("max_distance_meters", o.max_distance_meters);
  v("max_angle_radians", o.max_angle_radians);
}
template <typename V> void Fields(V& v, RangeDataInserterOptions& o) {
  v("hit_probability", o.hit_probability);
  v("miss_probability", o.miss_probability);
  v("insert_free_space", o.insert_free_space);
}
template <typename V> void Fields(V& v, SubmapsOptions& o) {
  v("num_range_data", o.num_range_data);
  v("resolution", o.resolution);
  v("initial_size", o.initial_size);
  v("range_data_inserter", o.range_data_inserter);
}
template <typename V> void Fields(V& v, LocalTrajectoryBuilderOptions& o) {
  v("range_data", o.range_data);
  v("voxel_filter_size", o.voxel_filter_size);
  v("adaptive_voxel_filter", o.adaptive_voxel_filter);
  v("use_online_correlative_scan_matching", o.use_online_correlative_scan_matching);
  v("real_time_correlative_scan_matcher", o.real_time_correlative_scan_matcher);
  v("gauss_newton_scan_matcher", o.gauss_newton_scan_matcher);
  v("motion_filter", o.motion_filter);
  v("submaps", o.submaps);
}
template <typename V> void Fields(V& v, FastCorrelativeScanMatcherOptions& o) {
  v("linear_search_window", o.linear_search_window);
  v("angular_search_window", o.angular_search_window);
  v("branch_and_bound_depth", o.branch_and_bound_depth);
  v("max_range_for_angular_step", o.max_range_for_angular_step);
}
template <typename V> void Fields(V& v, ConstraintBuilderOptions& o) {
  v("sampling_ratio", o.sampling_ratio);
  v("max_constraint_distance", o.max_constraint_distance);
  v("min_score", o.min_score);
  v("adaptive_voxel_filter", o.adaptive_voxel_filter);
  v("fast_correlative_scan_matcher", o.fast_correlative_scan_matcher);
  v("gauss_newton_scan_matcher", o.gauss_newton_scan_matcher);
  v("max_cached_submaps", o.max_cached_submaps);
  v("max_free_space_fraction", o.max_free_space_fraction);
  v("free_space_probability", o.free_space_probability);
  v("min_translation_information_ratio", o.min_translation_information_ratio);
}
template <typename V> void Fields(V& v, LoopClosureGateOptions& o) {
  v("enabled", o.enabled);
  v("translation_floor", o.translation_floor);
  v("translation_rate", o.translation_rate);
  v("rotation_floor", o.rotation_floor);
  v("rotation_rate", o.rotation_rate);
  v("large_correction", o.large_correction);
  v("high_score", o.high_score);
  v("agreement_nodes", o.agreement_nodes);
  v("agreement_translation", o.agreement_translation);
  v("agreement_rotation", o.agreement_rotation);
}
template <typename V> void Fields(V& v, OptimizationOptions& o) {
  v("max_iterations", o.max_iterations);
  v("function_tolerance", o.function_tolerance);
  v("initial_lambda", o.initial_lambda);
}
template <typename V> void Fields(V& v, PoseGraphOptions& o) {
  v("loop_closure_enabled", o.loop_closure_enabled);
  v("optimize_every_n_nodes", o.optimize_every_n_nodes);
  v("optimize_after_loop_closures", o.optimize_after_loop_closures);
  v("min_nodes_between_optimizations", o.min_nodes_between_optimizations);
  v("optimize_on_position_prior", o.optimize_on_position_prior);
  v("max_searches_per_node", o.max_searches_per_node);
  v("new_node_searches_first", o.new_node_searches_first);
  v("max_searches_per_scan", o.max_searches_per_scan);
  v("gate_distance_through_graph", o.gate_distance_through_graph);
  v("gate_bounds_search_window", o.gate_bounds_search_window);
  v("constraint_builder", o.constraint_builder);
  v("loop_closure_gate", o.loop_closure_gate);
  v("optimization", o.optimization);
  v("matcher_translation_weight", o.matcher_translation_weight);
  v("matcher_rotation_weight", o.matcher_rotation_weight);
  v("local_slam_translation_weight", o.local_slam_translation_weight);
  v("local_slam_rotation_weight", o.local_slam_rotation_weight);
  v("odometry_translation_weight", o.odometry_translation_weight);
  v("odometry_rotation_weight", o.odometry_rotation_weight);
  v("loop_closure_translation_weight", o.loop_closure_translation_weight);
  v("loop_closure_rotation_weight", o.loop_closure_rotation_weight);
  v("loop_closure_loss", o.loop_closure_loss);
  v("loop_closure_loss_scale", o.loop_closure_loss_scale);
}
template <typename V> void Fields(V& v, SlamOptions& o) {
  v("local", o.local);
  v("pose_graph", o.pose_graph);
  v("use_yaw_priors", o.use_yaw_priors);
  v("yaw_prior_sigma", o.yaw_prior_sigma);
  v("position_fix_sigma", o.position_fix_sigma);
}

const char* LossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "none";
}

template <typename T>
constexpr bool kIsLeaf = std::is_arithmetic_v<T> || std::is_same_v<T, RobustLoss>;

class Reader {
 public:
  Reader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) throw std::invalid_argument(Where() + ": expected an object");
  }

  template <typename T>
  void operator()(const char* key, T& value) {
    known_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) return;
    const std::string path = path_.empty() ? key : path_ + "." + key;
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) throw std::invalid_argument(path + ": expected true or false");
      value = it->template get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer()) throw std::invalid_argument(path + ": expected an integer");
      value = it->template get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!it->is_number()) throw std::invalid_argument(path + ": expected a number");
      value = it->template get<T>();
    } else if constexpr (std::is_same_v<T, RobustLoss>) {
      const std::string name = it->is_string() ? it->template get<std::string>() : "";
      if (name == "none") value = RobustLoss::kNone;
      else if (name == "huber") value = RobustLoss::kHuber;
      else if (name == "cauchy") value = RobustLoss::kCauchy;
      else throw std::invalid_argument(path + ": expected \"none\", \"huber\" or \"cauchy\"");
    } else {
      Reader child(*it, path);
      Fields(child, value);
      child.CheckUnknown();
    }
  }

  void CheckUnknown() const {
    for (const auto& [key, unused] : object_.items()) {
      if (!known_.count(key)) {
        throw std::invalid_argument((path_.empty() ? key : path_ + "." + key) + ": unknown option");
      }
    }
  }

 private:
  std::string Where() const { return path_.empty() ? "slam options" : path_; }

  const json& object_;
  std::string path_;
  std::set<std::string> known_;
};

class Writer {
 public:
  explicit Writer(json* out) : out_(out) {}
  template <typename T>
  void operator()(const char* key, T& value) {
    if constexpr (std::is_same_v<T, RobustLoss>) {
      (*out_)[key] = LossName(value);
    } else if constexpr (kIsLeaf<T>) {
      (*out_)[key] = value;
    } else {
      json child = json::object();
      Writer w(&child);
      Fields(w, value);
      (*out_)[key] = std::move(child);
    }
  }

 private:
  json* out_;
};

}  // namespace

SlamOptions SlamOptionsFromJson(const json& object, const SlamOptions& defaults) {
  SlamOptions options = defaults;
  Reader reader(object, "");
  Fields(reader, options);
  reader.CheckUnknown();
  return options;
}

json SlamOptionsToJson(const SlamOptions& options) {
  SlamOptions copy = options;
  json out = json::object();
  Writer writer(&out);
  Fields(writer, copy);
  return out;
}

SlamOptions LoadSlamOptionsFile(const std::string& path, const SlamOptions& defaults) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open");
  json object;
  try {
    in >> object;
  } catch (const json::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  return SlamOptionsFromJson(object, defaults);
}

}  // namespace youbot::autonomy::slam
