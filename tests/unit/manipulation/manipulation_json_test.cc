// Manipulation options from JSON: defaults kept, fields read, typos rejected.
#include "server/autonomy/manipulation/manipulation_json.h"

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

TEST(ManipulationJson, ReadsFieldsKeepsDefaultsAndRejectsUnknownKeys) {
  GraspOptions g;
  std::string error;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"grip_depth": 0.01, "limit_margin": 0.05})"), &g, &error))
      << error;
  EXPECT_DOUBLE_EQ(g.grip_depth, 0.01);
  EXPECT_DOUBLE_EQ(g.limit_margin, 0.05);
  EXPECT_FALSE(g.allow_flip);  // the default, kept
  EXPECT_DOUBLE_EQ(g.lift_height, GraspOptions{}.lift_height);
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"grip_dept": 0.01})"), &g, &error));
  EXPECT_NE(error.find("grip_dept"), std::string::npos);
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"lift_height": "high"})"), &g, &error));

  MotionOptions m;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"joint_speed": [1, 1, 1, 1, 1], "retract": [0, 0.1, 0.2, 0.3, 0], "ik": {"limit_margin": 0.01}})"),
                          &m, &error))
      << error;
  EXPECT_DOUBLE_EQ(m.joint_speed[0], 1.0);
  EXPECT_DOUBLE_EQ(m.retract[3], 0.3);
  EXPECT_DOUBLE_EQ(m.ik.limit_margin, 0.01);
  EXPECT_TRUE(m.symmetric_gripper);

  ArmGeometry a;
  ASSERT_TRUE(LoadOptions(OptionsToJson(ArmGeometry{}), &a, &error)) << error;
  EXPECT_DOUBLE_EQ(a.l2, 0.155);
  PlacementOptions p;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"spacing": 0.12})"), &p, &error)) << error;
  EXPECT_DOUBLE_EQ(p.spacing, 0.12);
  DockOptions d;
  EXPECT_TRUE(LoadOptions(nlohmann::json::parse(R"({"standoff": 0.65})"), &d, &error));
  EXPECT_DOUBLE_EQ(d.standoff, 0.65);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
