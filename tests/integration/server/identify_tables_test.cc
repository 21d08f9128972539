// IdentifyTables end to end in-process: on the default house, explore, identify, and score
// the tables against ground truth (centre, radius, kind); the API's preconditions and the
// places the result is served from (mission result, ListTables, map snapshots).
#include <cmath>
#include <cstdio>

#include "tests/integration/server/test_server.h"

namespace youbot::test {
namespace {

using namespace std::chrono_literals;

// A map-frame point in the world frame, with the map origin's pose in the world.
std::pair<double, double> ToWorld(const v1::Pose2D& origin, double x, double y) {
  const double c = std::cos(origin.yaw()), s = std::sin(origin.yaw());
  return {origin.x() + c * x - s * y, origin.y() + s * x + c * y};
}

TEST_F(ServerTest, IdentifyTablesNeedsAnExploredMap) {
  v1::IdentifyTablesRequest req;
  v1::Mission m;
  auto c1 = Ctx();
  const grpc::Status st = mission_->IdentifyTables(c1.get(), req, &m);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("explore"), std::string::npos) << st.error_message();
  v1::ListTablesResponse tables;
  auto c2 = Ctx(false);
  ASSERT_TRUE(map_->ListTables(c2.get(), {}, &tables).ok());
  EXPECT_EQ(tables.tables_size(), 0);
}

// Map snapshots far apart: the identified tables must reach the snapshot when they change,
// before the mission's end is visible, not at the next period (a snapshot taken right
// after the mission once had none).
class IdentifyTablesServerTest : public ServerTest {
 protected:
  void Configure(server::ServerConfig& config) override { config.map_period = 1e3; }
};

TEST_F(IdentifyTablesServerTest, IdentifyTablesOnTheDefaultHouseMatchesGroundTruth) {
  v1::ExploreRequest explore;
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->Explore(c1.get(), explore, &m).ok());
  const v1::Mission explored = WaitTerminal(m.id(), 900.0);
  ASSERT_EQ(explored.state(), v1::SUCCEEDED) << explored.error();

  v1::IdentifyTablesRequest req;
  req.set_request_id("identify-1");
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->IdentifyTables(c2.get(), req, &m).ok());
  EXPECT_EQ(m.kind(), v1::IDENTIFY_TABLES);
  const v1::Mission done = WaitTerminal(m.id(), 900.0);
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error();
  std::printf("identify: %.1f s of sim time, %d tables\n", done.finished_sim_time() - done.created_sim_time(),
              done.identify_tables().tables_size());

  const v1::GroundTruth truth = Truth();
  ASSERT_EQ(truth.tables_size(), 3);
  const auto& found = done.identify_tables().tables();
  EXPECT_EQ(found.size(), 3);
  for (const v1::TableTruth& t : truth.tables()) {
    const v1::TableObservation* best = nullptr;
    double best_d = 1e9;
    for (const auto& f : found) {
      const auto [x, y] = ToWorld(truth.map_origin_in_world(), f.x(), f.y());
      const double d = std::hypot(x - t.x(), y - t.y());
      if (d < best_d) {
        best_d = d;
        best = &f;
      }
    }
    ASSERT_NE(best, nullptr) << t.name();
    std::printf("  %s truth %s: centre error %.1f mm, radius %.4f (truth %.4f), kind %s conf %.2f, %d objects\n",
                t.name().c_str(), v1::TableKind_Name(t.kind()).c_str(), 1e3 * best_d, best->radius(), t.radius(),
                v1::TableKind_Name(best->kind()).c_str(), best->confidence(), best->objects_size());
    EXPECT_LT(best_d, 0.05) << t.name();
    EXPECT_LT(std::abs(best->radius() - t.radius()), 0.02) << t.name();
    EXPECT_EQ(best->kind(), t.kind()) << t.name();
    EXPECT_GT(best->confidence(), 0.0) << t.name();
  }

  v1::ListTablesResponse listed;
  auto c3 = Ctx(false);
  ASSERT_TRUE(map_->ListTables(c3.get(), {}, &listed).ok());
  EXPECT_EQ(listed.tables_size(), found.size());
  v1::MapSnapshot snap;
  auto c4 = Ctx(false);
  ASSERT_TRUE(map_->GetMap(c4.get(), {}, &snap).ok());
  EXPECT_EQ(snap.tables_size(), found.size());

  // A Reset makes a new world: the old world's tables are not served for it.
  v1::ResetResponse reset;
  auto c5 = Ctx();
  ASSERT_TRUE(sim_->Reset(c5.get(), {}, &reset).ok());
  v1::ListTablesResponse after_reset;
  auto c6 = Ctx(false);
  ASSERT_TRUE(map_->ListTables(c6.get(), {}, &after_reset).ok());
  EXPECT_EQ(after_reset.tables_size(), 0);
}

// One call from a fresh house: explore_first explores, then identifies.
TEST_F(ServerTest, IdentifyTablesWithExploreFirstExploresThenIdentifies) {
  v1::IdentifyTablesRequest req;
  req.set_explore_first(true);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->IdentifyTables(c1.get(), req, &m).ok());
  const v1::Mission done = WaitTerminal(m.id(), 900.0);
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error();
  const v1::GroundTruth truth = Truth();
  ASSERT_EQ(done.identify_tables().tables_size(), truth.tables_size());
  int right = 0;
  for (const v1::TableTruth& t : truth.tables()) {
    for (const auto& f : done.identify_tables().tables()) {
      const auto [x, y] = ToWorld(truth.map_origin_in_world(), f.x(), f.y());
      if (std::hypot(x - t.x(), y - t.y()) < 0.05 && f.kind() == t.kind()) ++right;
    }
  }
  EXPECT_EQ(right, truth.tables_size());
  // A second identification needs no exploring: the map is explored now.
  v1::IdentifyTablesRequest again;
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->IdentifyTables(c2.get(), again, &m).ok());
  const v1::Mission second = WaitTerminal(m.id(), 900.0);
  EXPECT_EQ(second.state(), v1::SUCCEEDED) << second.error();
  EXPECT_EQ(second.identify_tables().tables_size(), truth.tables_size());
}

}  // namespace
}  // namespace youbot::test
