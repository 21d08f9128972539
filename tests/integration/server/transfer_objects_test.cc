// TransferObjects end to end in-process on the default house: explore, identify, then the
// API's checks against the identified tables (an unknown id names the field and the known
// ids; source and target the same table), the tables in streamed map snapshots, and the
// transfer from the easy table, checked against ground truth for its wiring: the result
// lists each object of the easy table, its "moved" count equals the objects on the target
// and its "standing" count the ones standing there (tilt < 10 deg), each object not moved
// has a reason, none is on the floor.
// Then a transfer back, from the target table (the objects just moved stand apart there)
// to the easy one by their ids, cancelled at its first grasp attempt, goes CANCELING while
// the arm is made safe, then CANCELED. (It was a transfer from the hard table, whose
// packed objects the behaviour often refuses before any grasp, so the step was skipped.)
#include <cmath>
#include <cstdio>

#include "tests/integration/server/test_server.h"

namespace youbot::test {
namespace {

using namespace std::chrono_literals;

constexpr double kMaxTilt = 10.0 * M_PI / 180.0;

bool IsTerminalState(v1::MissionState s) { return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELED; }

TEST_F(ServerTest, TransferObjectsFromTheEasyTableOnTheDefaultHouse) {
  v1::IdentifyTablesRequest identify;
  identify.set_explore_first(true);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->IdentifyTables(c1.get(), identify, &m).ok());
  const v1::Mission identified = WaitTerminal(m.id(), 1200.0);
  ASSERT_EQ(identified.state(), v1::SUCCEEDED) << identified.error();
  const auto& tables = identified.identify_tables().tables();
  ASSERT_EQ(tables.size(), 3);

  // Map snapshots carry the identified tables (the stream serves the Hub's snapshot as is).
  {
    v1::StreamMapRequest stream;
    stream.set_max_rate_hz(10);
    auto ctx = Ctx(false, 30);
    auto reader = map_->StreamMap(ctx.get(), stream);
    // The first snapshot may predate the identification's end by one publish period.
    v1::MapSnapshot snap;
    for (int i = 0; i < 50 && reader->Read(&snap) && snap.tables_size() == 0; ++i) {
    }
    EXPECT_EQ(snap.tables_size(), tables.size());
    for (const auto& t : snap.tables()) {
      bool known = false;
      for (const auto& f : tables) known = known || (f.id() == t.id() && f.kind() == t.kind());
      EXPECT_TRUE(known) << t.id();
    }
    ctx->TryCancel();
    reader->Finish();
  }

  std::string easy, empty;
  for (const auto& t : tables) {
    if (t.kind() == v1::EASY) easy = t.id();
    if (t.kind() == v1::EMPTY) empty = t.id();
  }
  ASSERT_FALSE(easy.empty());
  ASSERT_FALSE(empty.empty());

  // Checks against the identification, at the RPC.
  {
    v1::TransferObjectsRequest bad;
    bad.set_source_table_id("no-such-table");
    auto ctx = Ctx();
    const grpc::Status st = mission_->TransferObjects(ctx.get(), bad, &m);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
    EXPECT_NE(st.error_message().find("source_table_id"), std::string::npos) << st.error_message();
    EXPECT_NE(st.error_message().find(easy), std::string::npos) << "lists the known ids: " << st.error_message();
    v1::TransferObjectsRequest same;
    same.set_source_table_id(empty);
    auto ctx2 = Ctx();
    const grpc::Status st2 = mission_->TransferObjects(ctx2.get(), same, &m);
    EXPECT_EQ(st2.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st2.error_message();
    v1::TransferObjectsRequest target;
    target.set_target_table_id("nope");
    auto ctx3 = Ctx();
    const grpc::Status st3 = mission_->TransferObjects(ctx3.get(), target, &m);
    EXPECT_EQ(st3.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st3.error_message();
    EXPECT_NE(st3.error_message().find("target_table_id"), std::string::npos) << st3.error_message();
  }

  // The transfer, by the easy table's id this time (the default, EASY, resolves the same).
  const v1::GroundTruth before = Truth();
  std::string easy_truth, empty_truth;
  for (const auto& t : before.tables()) {
    if (t.kind() == v1::EASY) easy_truth = t.name();
    if (t.kind() == v1::EMPTY) empty_truth = t.name();
  }
  int on_easy = 0;
  for (const auto& o : before.objects()) on_easy += o.on_table() == easy_truth;
  ASSERT_GT(on_easy, 0);

  v1::TransferObjectsRequest req;
  req.set_request_id("transfer-easy");
  req.set_source_table_id(easy);
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->TransferObjects(c2.get(), req, &m).ok());
  EXPECT_EQ(m.kind(), v1::TRANSFER_OBJECTS);
  const v1::Mission done = WaitTerminal(m.id(), 1800.0);
  std::printf("transfer: %s after %.1f s of sim time, phase '%s', error '%s', %u moved, %u failed\n",
              v1::MissionState_Name(done.state()).c_str(), done.finished_sim_time() - done.created_sim_time(),
              done.phase().c_str(), done.error().c_str(), done.transfer_objects().moved(),
              done.transfer_objects().failed());
  // The wiring: the result lists every object of the easy table, agrees with ground truth
  // and gives a reason for each one not moved; none falls. (Whether all were moved is the
  // e2e test's bar, tests/e2e/test_transfer.py.)
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error();
  EXPECT_EQ(done.transfer_objects().objects_size(), on_easy);
  EXPECT_EQ(done.transfer_objects().moved() + done.transfer_objects().failed(),
            static_cast<uint32_t>(done.transfer_objects().objects_size()));
  for (const auto& o : done.transfer_objects().objects()) {
    if (!o.moved()) {
      EXPECT_FALSE(o.reason().empty()) << "object " << o.index();
    }
  }

  const v1::GroundTruth after = Truth();
  int on_target = 0, standing = 0;
  for (const auto& o : after.objects()) {
    EXPECT_FALSE(o.on_floor()) << o.name();
    if (o.on_table() == empty_truth) ++on_target;
    if (o.on_table() == empty_truth && o.tilt() < kMaxTilt) ++standing;
  }
  EXPECT_EQ(static_cast<uint32_t>(on_target), done.transfer_objects().moved());
  EXPECT_EQ(static_cast<uint32_t>(standing), done.transfer_objects().standing());
  std::printf("transfer: %d of %d easy-table objects on the target, %d standing\n", on_target, on_easy, standing);

  // Cancel mid-transfer: CANCELING while the arm is made safe, with the base at rest, then
  // CANCELED; nothing falls.
  if (on_target == 0) GTEST_SKIP() << "nothing reached the target table to transfer back";
  v1::TransferObjectsRequest back;
  back.set_source_table_id(empty);
  back.set_target_table_id(easy);
  auto c3 = Ctx();
  ASSERT_TRUE(mission_->TransferObjects(c3.get(), back, &m).ok());
  v1::Mission now;
  const bool grasping = WaitFor([&] {
    v1::GetMissionRequest get;
    get.set_id(m.id());
    auto ctx = Ctx(false);
    return mission_->GetMission(ctx.get(), get, &now).ok() &&
           (IsTerminalState(now.state()) || now.progress().attempts() > 0);
  }, 900s);
  ASSERT_TRUE(grasping) << "phase " << now.phase();
  ASSERT_EQ(now.state(), v1::RUNNING) << "the transfer back ended before a grasp attempt ("
                                      << now.transfer_objects().moved() << " moved, "
                                      << now.transfer_objects().failed() << " failed): " << now.error();
  v1::CancelMissionRequest cancel;
  cancel.set_id(m.id());
  v1::Mission canceling;
  auto c4 = Ctx();
  ASSERT_TRUE(mission_->CancelMission(c4.get(), cancel, &canceling).ok());
  std::printf("cancel mid-transfer (phase '%s'): %s '%s'\n", now.phase().c_str(),
              v1::MissionState_Name(canceling.state()).c_str(), canceling.phase().c_str());
  EXPECT_TRUE(canceling.state() == v1::CANCELING || canceling.state() == v1::CANCELED);
  EXPECT_EQ(State().commanded_velocity().forward(), 0.0);
  const v1::Mission ended = WaitTerminal(m.id(), 120.0);
  EXPECT_EQ(ended.state(), v1::CANCELED) << ended.error();
  const v1::GroundTruth canceled_truth = Truth();  // a range-for over Truth().objects() dangles
  for (const auto& o : canceled_truth.objects()) EXPECT_FALSE(o.on_floor()) << o.name();
}

}  // namespace
}  // namespace youbot::test
