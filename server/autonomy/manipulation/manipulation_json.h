// JSON for every manipulation option struct: absent fields keep their defaults. Use
// LoadOptions (server/autonomy/perception/options_json.h) to also reject unknown fields and
// wrong types:
//   GraspOptions o;
//   std::string error;
//   if (!LoadOptions(config["grasp"], &o, &error)) ...
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_MANIPULATION_JSON_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_MANIPULATION_JSON_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/manipulation/arm_kinematics.h"
#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/perception/options_json.h"

namespace youbot::autonomy::manipulation {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ArmGeometry, j1, j2, l2, l3, j5, grasp_offset, lower, upper)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(IkOptions, limit_margin, roll_symmetric, allow_flip, allow_elbow_down,
                                                seed_weights, flip_penalty, elbow_down_penalty, reach_tolerance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MotionOptions, joint_speed, linear_speed, angular_speed, min_duration,
                                                dt, max_joint_step, check_step, retract, held_retract_j2,
                                                held_retract_margin, link_radius, sphere_step, robot_margin,
                                                table_margin, held_margin, floor_margin, ik,
                                                symmetric_gripper)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DockOptions, standoff, bearing_search, bearing_step,
                                                alignment_tolerance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GraspOptions, base_size, preferred_pitch, min_top_pitch, pitch_step,
                                                grip_depth, tip_clearance, pad_half_length, pad_half_width,
                                                palm_clearance, approach_distance, max_face_misalignment,
                                                lift_height, lift_clear, lift_pull, side_min_height, side_box_alignment, allow_side,
                                                max_opening, opening_margin, closed_gap, held_tolerance,
                                                place_clearance, limit_margin, allow_flip, neighbour_margin,
                                                lying_grip)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StowOptions, min_reach, max_reach, min_height, max_height, step,
                                                via_rises, via_pulls)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PlacementOptions, rim_margin, spacing, ring_step, min_ring_radius)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ArmSequenceOptions, settle_tolerance, settle_timeout, gripper_time, grasp)

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_MANIPULATION_JSON_H_
