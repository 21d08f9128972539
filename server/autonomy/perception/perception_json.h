// JSON for every perception option struct: absent fields keep their defaults. Use
// LoadOptions (options_json.h) to also reject unknown fields and wrong types:
//   TableAnalysisOptions o;
//   std::string error;
//   if (!LoadOptions(config["table_analysis"], &o, &error)) ...
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_PERCEPTION_JSON_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_PERCEPTION_JSON_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/perception/circle_fit.h"
#include "server/autonomy/perception/clustering.h"
#include "server/autonomy/perception/depth_cloud.h"
#include "server/autonomy/perception/object_estimator.h"
#include "server/autonomy/perception/options_json.h"
#include "server/autonomy/perception/table_classifier.h"
#include "server/autonomy/perception/table_detector.h"
#include "server/autonomy/perception/table_top.h"

namespace youbot::autonomy::perception {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GeometricFitOptions, max_iterations, tolerance, huber_delta)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RansacCircleOptions, iterations, inlier_threshold, fixed_radius,
                                                min_radius, max_radius, min_inliers, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TableDetectorOptions, table_radius, radius_tolerance,
                                                occupied_threshold, suppress_walls, wall_min_length, wall_max_gap,
                                                wall_band, target_radius_pixels, blur_sigma_pixels, canny_high,
                                                min_hough_candidates, max_hough_candidates, start_accumulator,
                                                min_accumulator, ring_vote_candidates, support_band, angular_bins,
                                                min_support, max_rms, max_center_shift, max_interior_occupied,
                                                interior_margin, exterior_width, max_radius_error, nms_distance,
                                                max_results)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StitchOptions, min_range, max_range, remove_robot,
                                                robot_half_length, robot_half_width, robot_height, voxel)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TableTopOptions, nominal_height, height_search, plane_tolerance,
                                                nominal_radius, search_margin, side_min_z, side_top_margin,
                                                edge_weight, edge_bins, ransac_threshold, max_radius_error,
                                                center_from_nominal_radius, min_points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ClusterOptions, tolerance, adaptive, adaptive_factor,
                                                max_tolerance, min_points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ObjectModelOptions, base_size, min_height, max_height,
                                                height_tolerance, footprint_tolerance, surface_tolerance, cap_band,
                                                bottom_margin, min_inlier_fraction, max_standing_tilt, lean_evidence_ratio, slice_depth, max_overlap,
                                                min_points,
                                                max_objects_per_cluster)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TableClassifierOptions, min_object_points, touch_gap,
                                                gap_softness, tilt_threshold, tilt_softness, merge_softness)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TableAnalysisOptions, table, cluster, object, classify,
                                                min_above_top, max_above_top, edge_margin, fragment_points)

}  // namespace youbot::autonomy::perception

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_PERCEPTION_JSON_H_
