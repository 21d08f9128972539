// MapService: GetMap before and after the first scan, StreamMap, ExportMap (PGM+YAML in
// ROS map_server format, PNG) in chunks, and ListTables.
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "test_server.h"

namespace youbot::test {
namespace {
using namespace std::chrono_literals;

std::map<std::string, std::string> Export(v1::MapService::Stub& stub, const v1::ExportMapRequest& req,
                                          grpc::Status* status) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 20s);
  auto reader = stub.ExportMap(&ctx, req);
  std::map<std::string, std::string> files;
  v1::ExportMapChunk chunk;
  while (reader->Read(&chunk)) {
    EXPECT_LE(chunk.data().size(), 64u * 1024u);
    std::string& f = files[chunk.file_name()];
    EXPECT_EQ(chunk.offset(), f.size());
    f += chunk.data();
    EXPECT_LE(f.size(), chunk.total_size());
  }
  *status = reader->Finish();
  return files;
}

class MapTest : public ServerTest {
 protected:
  v1::MapSnapshot WaitForMap() {
    v1::MapSnapshot map;
    EXPECT_TRUE(WaitFor([&] {
      auto ctx = Ctx(false);
      return map_->GetMap(ctx.get(), {}, &map).ok();
    }, 20s));
    return map;
  }
};

TEST_F(MapTest, NoMapBeforeTheFirstScanThenAGrid) {
  v1::SimulationStatus st;
  auto c1 = Ctx();
  ASSERT_TRUE(sim_->Pause(c1.get(), {}, &st).ok());
  v1::ResetResponse resp;
  auto c2 = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(c2.get(), {}, &resp).ok());  // paused: no tick, no scan yet
  v1::MapSnapshot map;
  auto c3 = Ctx(false);
  grpc::Status s = map_->GetMap(c3.get(), {}, &map);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  v1::ExportMapRequest req;
  grpc::Status es;
  Export(*map_, req, &es);
  EXPECT_EQ(es.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  auto c4 = Ctx();
  ASSERT_TRUE(sim_->Resume(c4.get(), {}, &st).ok());
  map = WaitForMap();
  const auto& g = map.grid();
  EXPECT_GT(g.width(), 0u);
  EXPECT_GT(g.height(), 0u);
  EXPECT_EQ(g.data().size(), static_cast<size_t>(g.width()) * g.height());
  EXPECT_GT(g.resolution(), 0.0);
  EXPECT_GT(map.version(), 0u);
  size_t known = 0;
  for (char c : g.data()) known += c != -1;
  EXPECT_GT(known, 100u);
}

TEST_F(MapTest, StreamMapSendsSnapshotsAndRejectsABadRate) {
  WaitForMap();
  v1::StreamMapRequest req;
  req.set_max_rate_hz(20);
  auto ctx = Ctx(false, 30);
  auto reader = map_->StreamMap(ctx.get(), req);
  v1::MapSnapshot m;
  ASSERT_TRUE(reader->Read(&m));
  EXPECT_GT(m.grid().width(), 0u);
  ctx->TryCancel();
  reader->Finish();
  req.set_max_rate_hz(std::numeric_limits<double>::quiet_NaN());
  auto bad = Ctx(false);
  auto r2 = map_->StreamMap(bad.get(), req);
  EXPECT_FALSE(r2->Read(&m));
  EXPECT_EQ(r2->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(MapTest, ExportsPgmYamlAndPng) {
  // The first snapshot holds one scan: its free cells are only "probably free" (occupancy
  // 42, between free_thresh and occupied_thresh), which map_server's trinary mode reads as
  // unknown (205). After a few scans they are confidently free (<= 19, pixel 254).
  v1::MapSnapshot map;
  ASSERT_TRUE(WaitFor([&] {
    auto ctx = Ctx(false);
    if (!map_->GetMap(ctx.get(), {}, &map).ok()) return false;
    size_t free = 0;
    for (char c : map.grid().data()) free += c >= 0 && c <= 19;
    return free > 100;
  }, 20s));
  v1::ExportMapRequest req;
  req.set_format(v1::PGM_YAML);
  req.set_name("house");
  grpc::Status st;
  auto files = Export(*map_, req, &st);
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(files.count("house.pgm"), 1u);
  ASSERT_EQ(files.count("house.yaml"), 1u);
  const std::string& pgm = files["house.pgm"];
  ASSERT_EQ(pgm.rfind("P5\n", 0), 0u);
  // Header: P5, a comment, "W H", "255"; then W*H bytes.
  const std::string dims = std::to_string(map.grid().width()) + " " + std::to_string(map.grid().height()) + "\n255\n";
  const size_t at = pgm.find(dims);
  ASSERT_NE(at, std::string::npos);
  const std::string pixels = pgm.substr(at + dims.size());
  EXPECT_GE(pixels.size(), static_cast<size_t>(map.grid().width()) * map.grid().height());
  std::set<unsigned char> values(pixels.begin(), pixels.end());
  for (unsigned char v : values) EXPECT_TRUE(v == 0 || v == 205 || v == 254) << int(v);
  EXPECT_TRUE(values.count(254));
  const std::string& yaml = files["house.yaml"];
  for (const char* key : {"image: house.pgm", "resolution: ", "origin: [", "negate: 0",
                          "occupied_thresh: 0.65", "free_thresh: 0.196"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key << " in\n" << yaml;

  req.set_format(v1::PNG);
  req.clear_name();
  files = Export(*map_, req, &st);
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(files.count("map.png"), 1u);
  const std::string& png = files["map.png"];
  ASSERT_EQ(png.substr(0, 4), "\x89PNG");
  std::vector<uchar> buf(png.begin(), png.end());
  cv::Mat image = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, static_cast<int>(map.grid().width()));
  EXPECT_EQ(image.rows, static_cast<int>(map.grid().height()));

  req.set_format(static_cast<v1::MapFormat>(9));
  Export(*map_, req, &st);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  req.set_format(v1::PNG);
  req.set_name("../etc/x");
  Export(*map_, req, &st);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

// GetGroundTruth scores the live map against the true occupancy raster.
TEST_F(MapTest, GroundTruthScoresTheMapsCoverage) {
  v1::SimulationStatus st;
  auto c1 = Ctx();
  ASSERT_TRUE(sim_->Pause(c1.get(), {}, &st).ok());
  v1::ResetResponse resp;
  auto c2 = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(c2.get(), {}, &resp).ok());  // paused: no scan yet
  v1::GroundTruth none = Truth();
  EXPECT_EQ(none.map_version(), 0u);
  EXPECT_EQ(none.coverage(), 0.0);
  EXPECT_EQ(none.mapped_free_area(), 0.0);
  // The default house: about 15 x 15 m, most of it reachable.
  EXPECT_GT(none.reachable_free_area(), 150.0);
  EXPECT_LT(none.reachable_free_area(), 225.0);
  auto c3 = Ctx();
  ASSERT_TRUE(sim_->Resume(c3.get(), {}, &st).ok());
  v1::GroundTruth t;
  ASSERT_TRUE(WaitFor([&] {
    t = Truth();
    return t.free_coverage() > 0.0;
  }, 20s));
  // From the start pose the robot sees part of the house, not all of it.
  EXPECT_GT(t.map_version(), 0u);
  EXPECT_GT(t.coverage(), 0.05);
  EXPECT_LT(t.coverage(), 0.9);
  EXPECT_LE(t.free_coverage(), t.coverage());
  EXPECT_NEAR(t.mapped_free_area(), t.coverage() * t.reachable_free_area(), 1e-6);
  EXPECT_DOUBLE_EQ(t.reachable_free_area(), none.reachable_free_area());
  EXPECT_EQ(t.wall_contacts(), 0u);
  // The map frame starts at the robot's start pose.
  EXPECT_NEAR(t.map_origin_in_world().x(), -5.5, 1e-6);
  EXPECT_NEAR(t.map_origin_in_world().y(), 0.0, 1e-6);
}

TEST_F(MapTest, ListTablesIsEmptyBeforeIdentification) {
  v1::ListTablesResponse resp;
  auto ctx = Ctx(false);
  ASSERT_TRUE(map_->ListTables(ctx.get(), {}, &resp).ok());
  EXPECT_EQ(resp.tables_size(), 0);
}

}  // namespace
}  // namespace youbot::test
