// Scenario loader: every bad field is named in the error; good documents round-trip.
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/scenario/scenario.h"

namespace youbot::sim {
namespace {

using nlohmann::json;

json ValidDoc() {
  return json::parse(R"({
    "name": "test",
    "walls": [
      {"start": [-3.05, -3], "end": [3.05, -3]},
      {"start": [-3.05, 3], "end": [3.05, 3], "thickness": 0.1, "height": 0.5},
      {"start": [-3, -3], "end": [-3, 3]},
      {"start": [3, -3], "end": [3, 3]}
    ],
    "tables": [
      {"name": "t_empty", "center": [-1.5, 1.5], "kind": "empty"},
      {"name": "t_easy", "center": [1.5, 1.5], "kind": "easy", "radius": 0.4, "height": 0.185},
      {"name": "t_hard", "center": [0, -1.5], "kind": "hard"}
    ],
    "objects": [
      {"name": "o1", "shape": "box", "size": [0.05, 0.05, 0.1], "position": [1.5, 1.5, 0.235], "table": "t_easy"},
      {"shape": "cylinder", "size": [0.05, 0.05, 0.08], "position": [0, -1.5, 0.21],
       "rpy": [1.5707963, 0, 0], "table": "t_hard", "rgba": [0.1, 0.4, 0.9, 1]}
    ],
    "robot_start": {"x": 0, "y": 0.5, "yaw": 0.3},
    "localization": "gps_periodic",
    "noise": {"lidar_range_stddev": 0.01, "wheel_slip": 0.02, "depth_stddev": 0.001, "seed": 7}
  })");
}

std::string ErrorOf(const json& doc) {
  const ScenarioResult r = ParseScenario(doc.dump());
  EXPECT_FALSE(r.scenario.has_value()) << doc.dump();
  return r.error;
}

TEST(ScenarioTest, ValidDocumentParses) {
  const ScenarioResult r = ParseScenario(ValidDoc().dump());
  ASSERT_TRUE(r.scenario) << r.error;
  const Scenario& s = *r.scenario;
  EXPECT_EQ(s.name, "test");
  ASSERT_EQ(s.walls.size(), 4u);
  EXPECT_DOUBLE_EQ(s.walls[0].thickness, 0.1);
  ASSERT_EQ(s.tables.size(), 3u);
  EXPECT_EQ(s.tables[1].kind, TableKind::kEasy);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[1].name, "object_1");
  EXPECT_EQ(s.objects[1].shape, ObjectShape::kCylinder);
  EXPECT_FLOAT_EQ(s.objects[1].rgba[2], 0.9f);
  EXPECT_DOUBLE_EQ(s.robot_start.z(), 0.3);
  EXPECT_EQ(s.localization, LocalizationMode::kGpsPeriodic);
  EXPECT_EQ(s.noise.seed, 7u);
  EXPECT_DOUBLE_EQ(s.noise.wheel_slip, 0.02);
}

TEST(ScenarioTest, RoundTripThroughJson) {
  const ScenarioResult a = ParseScenario(ValidDoc().dump());
  ASSERT_TRUE(a.scenario);
  const std::string text = ScenarioToJson(*a.scenario);
  const ScenarioResult b = ParseScenario(text);
  ASSERT_TRUE(b.scenario) << b.error << "\n" << text;
  EXPECT_EQ(ScenarioToJson(*b.scenario), text);
  EXPECT_EQ(b.scenario->objects[1].position, a.scenario->objects[1].position);
  EXPECT_EQ(b.scenario->objects[1].rgba, a.scenario->objects[1].rgba);
  EXPECT_EQ(b.scenario->walls[3].end, a.scenario->walls[3].end);
}

struct BadCase {
  const char* what;
  std::function<void(json&)> mutate;
  const char* expected;  // substring of the error
};

class BadFieldTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadFieldTest, NamesTheField) {
  json doc = ValidDoc();
  GetParam().mutate(doc);
  const std::string error = ErrorOf(doc);
  EXPECT_NE(error.find(GetParam().expected), std::string::npos) << "error was: " << error;
}

const BadCase kBadCases[] = {
    {"missing walls", [](json& d) { d.erase("walls"); }, "walls: missing required field"},
    {"missing tables", [](json& d) { d.erase("tables"); }, "tables: missing required field"},
    {"missing start", [](json& d) { d.erase("robot_start"); }, "robot_start: missing required field"},
    {"missing start x", [](json& d) { d["robot_start"].erase("x"); }, "robot_start.x: missing required field"},
    {"walls not array", [](json& d) { d["walls"] = 3; }, "walls: expected an array"},
    {"no walls", [](json& d) { d["walls"] = json::array(); }, "walls: expected 1 to"},
    {"wall start wrong size", [](json& d) { d["walls"][2]["start"] = {1.0}; }, "walls[2].start: expected an array of 2 numbers"},
    {"wall start string", [](json& d) { d["walls"][1]["start"] = "0,0"; }, "walls[1].start: expected an array of 2 numbers"},
    {"wall coordinate string", [](json& d) { d["walls"][0]["end"][1] = "3"; }, "walls[0].end[1]: expected a number"},
    {"wall coordinate bool", [](json& d) { d["walls"][0]["end"][0] = true; }, "walls[0].end[0]: expected a number"},
    {"wall coordinate huge", [](json& d) { d["walls"][0]["end"][0] = 1e300; }, "walls[0].end[0]: expected a number in"},
    {"negative thickness", [](json& d) { d["walls"][1]["thickness"] = -0.1; }, "walls[1].thickness"},
    {"zero height", [](json& d) { d["walls"][3]["height"] = 0; }, "walls[3].height"},
    {"degenerate wall", [](json& d) { d["walls"][0]["end"] = d["walls"][0]["start"]; }, "walls[0].end: wall is shorter"},
    {"unknown wall key", [](json& d) { d["walls"][0]["colour"] = "red"; }, "walls[0].colour: unknown field"},
    {"unknown top key", [](json& d) { d["gravity"] = 9.81; }, "gravity: unknown field"},
    {"two tables", [](json& d) { d["tables"].erase(2); }, "tables: expected exactly 3 tables"},
    {"four tables", [](json& d) { d["tables"].push_back(d["tables"][0]); }, "tables: expected exactly 3 tables"},
    {"duplicate kind", [](json& d) { d["tables"][2]["kind"] = "easy"; }, "tables[2].kind: duplicate kind"},
    {"unknown kind", [](json& d) { d["tables"][1]["kind"] = "medium"; }, "tables[1].kind: unknown value \"medium\""},
    {"kind not string", [](json& d) { d["tables"][1]["kind"] = 2; }, "tables[1].kind: expected one of"},
    {"table center bad", [](json& d) { d["tables"][2]["center"] = {0, 1, 2}; }, "tables[2].center: expected an array of 2 numbers"},
    {"table center missing", [](json& d) { d["tables"][0].erase("center"); }, "tables[0].center: missing required field"},
    {"table negative radius", [](json& d) { d["tables"][0]["radius"] = -0.4; }, "tables[0].radius"},
    {"table huge height", [](json& d) { d["tables"][0]["height"] = 1e9; }, "tables[0].height"},
    {"table name empty", [](json& d) { d["tables"][0]["name"] = ""; }, "tables[0].name"},
    {"table name markup", [](json& d) { d["tables"][0]["name"] = "a\"/><geom"; }, "tables[0].name: names may contain only"},
    {"duplicate table name", [](json& d) { d["tables"][1]["name"] = "t_empty"; }, "tables[1].name: duplicate name"},
    {"overlapping tables", [](json& d) { d["tables"][2]["center"] = {-1.2, 1.4}; }, "tables[2].center: overlaps tables[0]"},
    {"object on unknown table", [](json& d) { d["objects"][0]["table"] = "nowhere"; }, "objects[0].table: no table named \"nowhere\""},
    {"object not over table", [](json& d) { d["objects"][0]["position"] = {1.0, 0.0, 0.3}; }, "objects[0].position: not above its table"},
    {"object below table top", [](json& d) { d["objects"][0]["position"][2] = 0.1; }, "objects[0].position[2]: below the top"},
    {"unknown shape", [](json& d) { d["objects"][1]["shape"] = "sphere"; }, "objects[1].shape: unknown value \"sphere\""},
    {"negative size", [](json& d) { d["objects"][0]["size"][2] = -0.1; }, "objects[0].size[2]"},
    {"cylinder size mismatch", [](json& d) { d["objects"][1]["size"] = {0.05, 0.04, 0.1}; }, "objects[1].size: a cylinder"},
    {"rgba out of range", [](json& d) { d["objects"][1]["rgba"][0] = 2; }, "objects[1].rgba[0]"},
    {"rgba too short", [](json& d) { d["objects"][1]["rgba"] = {1, 0, 0}; }, "objects[1].rgba: expected an array of 4 numbers"},
    {"rpy huge", [](json& d) { d["objects"][1]["rpy"][2] = 1e30; }, "objects[1].rpy[2]"},
    {"object not object", [](json& d) { d["objects"][0] = "box"; }, "objects[0]: expected an object"},
    {"duplicate object name", [](json& d) { d["objects"][1]["name"] = "o1"; }, "objects[1].name: duplicate name"},
    {"object named like a table", [](json& d) { d["objects"][0]["name"] = "t_hard"; }, "objects[0].name: duplicate name"},
    {"too many objects", [](json& d) { for (int i = 0; i < 201; ++i) d["objects"].push_back(d["objects"][1]); }, "objects: expected 0 to 200"},
    {"unknown localization", [](json& d) { d["localization"] = "slam"; }, "localization: unknown value \"slam\""},
    {"noise negative", [](json& d) { d["noise"]["lidar_range_stddev"] = -1; }, "noise.lidar_range_stddev"},
    {"noise seed float", [](json& d) { d["noise"]["seed"] = 1.5; }, "noise.seed: expected an integer"},
    {"noise seed negative", [](json& d) { d["noise"]["seed"] = -1; }, "noise.seed: expected an integer"},
    {"noise unknown key", [](json& d) { d["noise"]["odometry"] = 1; }, "noise.odometry: unknown field"},
    {"start yaw huge", [](json& d) { d["robot_start"]["yaw"] = 100; }, "robot_start.yaw"},
    {"start not object", [](json& d) { d["robot_start"] = {0, 0, 0}; }, "robot_start: expected an object"},
    {"bad version", [](json& d) { d["version"] = 2; }, "version: expected 1"},
    {"name not string", [](json& d) { d["name"] = 5; }, "name: expected a string"},
};

INSTANTIATE_TEST_SUITE_P(Scenario, BadFieldTest, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           std::string name = info.param.what;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

TEST(ScenarioTest, CommentKeysAreIgnored) {
  json doc = ValidDoc();
  doc["_comment"] = "hello";
  doc["tables"][0]["_note"] = 1;
  EXPECT_TRUE(ParseScenario(doc.dump()).scenario);
}

TEST(ScenarioTest, NotJsonAtAll) {
  for (const char* text : {"walls: []", "{\"walls\": [", "\x01\x02\xff", "{}}", "[1, 2,]", "nan", "{\"a\": NaN}"}) {
    const ScenarioResult r = ParseScenario(text);
    EXPECT_FALSE(r.scenario);
    EXPECT_NE(r.error.find("not valid JSON"), std::string::npos) << text << " -> " << r.error;
  }
}

TEST(ScenarioTest, EmptyAndWrongRoot) {
  EXPECT_NE(ParseScenario("").error.find("empty"), std::string::npos);
  EXPECT_NE(ParseScenario("  \n ").error.find("empty"), std::string::npos);
  EXPECT_NE(ParseScenario("[]").error.find("expected an object"), std::string::npos);
  EXPECT_NE(ParseScenario("42").error.find("expected an object"), std::string::npos);
  EXPECT_NE(ParseScenario("null").error.find("expected an object"), std::string::npos);
}

TEST(ScenarioTest, OverflowingNumberIsRejected) {
  std::string text = ValidDoc().dump();
  const std::string needle = "\"thickness\":0.1";
  const size_t at = text.find(needle);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, needle.size(), "\"thickness\":1e400");
  const ScenarioResult r = ParseScenario(text);
  EXPECT_FALSE(r.scenario);
  EXPECT_NE(r.error.find("walls[1].thickness"), std::string::npos) << r.error;
}

TEST(ScenarioTest, OversizedDocumentIsRejected) {
  std::string text = ValidDoc().dump();
  text.insert(text.size() - 1, ",\"_pad\":\"" + std::string(kMaxScenarioBytes, 'x') + "\"");
  const ScenarioResult r = ParseScenario(text);
  EXPECT_FALSE(r.scenario);
  EXPECT_NE(r.error.find("larger than"), std::string::npos) << r.error.substr(0, 200);
}

TEST(ScenarioTest, DeepNestingIsRejected) {
  const std::string text = "{\"walls\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  const ScenarioResult r = ParseScenario(text);
  EXPECT_FALSE(r.scenario);
  EXPECT_NE(r.error.find("nested deeper"), std::string::npos) << r.error;
}

TEST(ScenarioTest, TruncatedDocumentsNeverCrash) {
  const std::string text = ValidDoc().dump();
  for (size_t n = 0; n < text.size(); n += 7) {
    const ScenarioResult r = ParseScenario(text.substr(0, n));
    EXPECT_FALSE(r.scenario);
    EXPECT_FALSE(r.error.empty());
  }
}

TEST(ScenarioTest, MissingFileIsAnError) {
  const ScenarioResult r = LoadScenarioFile("/nonexistent/dir/scenario.json");
  EXPECT_FALSE(r.scenario);
  EXPECT_NE(r.error.find("cannot open"), std::string::npos);
}

TEST(ScenarioTest, DefaultHouseLoads) {
  const ScenarioResult r = LoadScenarioFile(DefaultScenarioPath());
  ASSERT_TRUE(r.scenario) << r.error;
  EXPECT_EQ(r.scenario->tables.size(), 3u);
  EXPECT_EQ(r.scenario->objects.size(), 10u);
  EXPECT_GE(r.scenario->walls.size(), 10u);
}

// The example in the schema README must stay valid.
TEST(ScenarioTest, ReadmeExampleParses) {
  std::ifstream in(std::string(YOUBOT_SIM_SOURCE_DIR) + "/scenarios/README.md");
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  const size_t begin = readme.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = readme.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const ScenarioResult r = ParseScenario(readme.substr(begin + 8, end - begin - 8));
  EXPECT_TRUE(r.scenario) << r.error;
}

}  // namespace
}  // namespace youbot::sim
