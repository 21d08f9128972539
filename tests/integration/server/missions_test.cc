// MissionService: scripted drive, explore wiring, idempotency, ABORTED, watch/wait/cancel,
// unknown ids, TransferObjects' preconditions and validation, and physics divergence.
#include <array>
#include <cmath>
#include <functional>
#include <thread>

#include <mujoco/mujoco.h>

#include "server/missions/transfer_objects_mission.h"
#include "test_server.h"

namespace youbot::test {
namespace {
using namespace std::chrono_literals;

TEST_F(ServerTest, ScriptedDriveRunsToSuccessAndIsIdempotent) {
  const v1::GroundTruth before = Truth();
  v1::ScriptedDriveRequest req;
  req.set_request_id("drive-1");
  v1::Mission m, again;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), req, &m).ok());
  EXPECT_EQ(m.kind(), v1::SCRIPTED_DRIVE);
  EXPECT_EQ(m.state(), v1::QUEUED);
  EXPECT_EQ(m.request_id(), "drive-1");
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c2.get(), req, &again).ok());
  EXPECT_EQ(again.id(), m.id());
  // The same request_id for another kind is a mistake.
  v1::ExploreRequest explore;
  explore.set_request_id("drive-1");
  v1::Mission other;
  auto c3 = Ctx();
  EXPECT_EQ(mission_->Explore(c3.get(), explore, &other).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  // Watch: the current state first, then every change, ending at SUCCEEDED.
  v1::WatchMissionRequest watch;
  watch.set_id(m.id());
  auto wctx = Ctx(false, 60);
  auto reader = mission_->WatchMission(wctx.get(), watch);
  std::vector<v1::Mission> seen;
  v1::Mission update;
  while (reader->Read(&update)) seen.push_back(update);
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().state(), v1::SUCCEEDED);
  bool saw_running = false;
  for (const auto& u : seen) saw_running = saw_running || u.state() == v1::RUNNING;
  EXPECT_TRUE(saw_running);
  EXPECT_DOUBLE_EQ(seen.back().progress().fraction(), 1.0);
  EXPECT_GT(seen.back().finished_sim_time(), seen.back().created_sim_time() + 5.0);

  // A repeat after the end still returns the same mission.
  auto c4 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c4.get(), req, &again).ok());
  EXPECT_EQ(again.id(), m.id());
  EXPECT_EQ(again.state(), v1::SUCCEEDED);

  const v1::GroundTruth after = Truth();
  const double moved = std::hypot(after.robot_pose().x() - before.robot_pose().x(),
                                  after.robot_pose().y() - before.robot_pose().y());
  EXPECT_GT(moved, 0.3);
  EXPECT_LT(State().commanded_velocity().forward(), 1e-9);

  v1::ListMissionsResponse list;
  auto c5 = Ctx(false);
  ASSERT_TRUE(mission_->ListMissions(c5.get(), {}, &list).ok());
  ASSERT_GE(list.missions_size(), 1);
  EXPECT_EQ(list.missions(0).id(), m.id());
}

TEST_F(ServerTest, ASecondMissionIsAbortedAndCancelStopsTheFirst) {
  SetSpeed(1.0);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), {}, &m).ok());
  v1::Mission second;
  auto c2 = Ctx();
  grpc::Status st = mission_->ScriptedDrive(c2.get(), {}, &second);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::ABORTED);
  EXPECT_NE(st.error_message().find(m.id()), std::string::npos);
  auto c3 = Ctx();
  EXPECT_EQ(mission_->Explore(c3.get(), {}, &second).error_code(), grpc::StatusCode::ABORTED);
  // Manual driving is refused while a mission drives.
  v1::SetBaseVelocityRequest drive;
  drive.mutable_velocity()->set_forward(0.1);
  v1::CommandAck ack;
  auto c4 = Ctx();
  EXPECT_EQ(robot_->SetBaseVelocity(c4.get(), drive, &ack).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);

  ASSERT_TRUE(WaitFor([&] { return State().commanded_velocity().forward() > 0.1; }, 5s));
  v1::CancelMissionRequest cancel;
  cancel.set_id(m.id());
  v1::Mission canceled;
  auto c5 = Ctx();
  ASSERT_TRUE(mission_->CancelMission(c5.get(), cancel, &canceled).ok());
  EXPECT_EQ(canceled.state(), v1::CANCELED);
  EXPECT_EQ(WaitTerminal(m.id()).state(), v1::CANCELED);
  EXPECT_TRUE(WaitFor([&] { return State().commanded_velocity().forward() == 0.0; }, 2s));
  // Cancelling again is harmless; a new mission may start.
  auto c6 = Ctx();
  EXPECT_TRUE(mission_->CancelMission(c6.get(), cancel, &canceled).ok());
  auto c7 = Ctx();
  EXPECT_TRUE(mission_->ScriptedDrive(c7.get(), {}, &second).ok());
}

TEST_F(ServerTest, UnknownAndMissingIdsAreNotFoundAndInvalid) {
  v1::Mission m;
  v1::GetMissionRequest get;
  get.set_id("m999");
  auto c1 = Ctx(false);
  EXPECT_EQ(mission_->GetMission(c1.get(), get, &m).error_code(), grpc::StatusCode::NOT_FOUND);
  get.set_id("");
  auto c2 = Ctx(false);
  EXPECT_EQ(mission_->GetMission(c2.get(), get, &m).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::CancelMissionRequest cancel;
  cancel.set_id("m999");
  auto c3 = Ctx();
  EXPECT_EQ(mission_->CancelMission(c3.get(), cancel, &m).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::WaitMissionRequest wait;
  wait.set_id("m999");
  auto c4 = Ctx(false);
  EXPECT_EQ(mission_->WaitMission(c4.get(), wait, &m).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::WatchMissionRequest watch;
  watch.set_id("m999");
  auto c5 = Ctx(false);
  auto reader = mission_->WatchMission(c5.get(), watch);
  EXPECT_FALSE(reader->Read(&m));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  v1::ExploreRequest explore;
  explore.set_request_id(std::string(200, 'r'));
  auto c6 = Ctx();
  EXPECT_EQ(mission_->Explore(c6.get(), explore, &m).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  explore.set_request_id("");
  explore.set_max_duration(-1);
  auto c7 = Ctx();
  EXPECT_EQ(mission_->Explore(c7.get(), explore, &m).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::ScriptedDriveRequest drive;
  drive.set_speed_scale(3);
  auto c8 = Ctx();
  EXPECT_EQ(mission_->ScriptedDrive(c8.get(), drive, &m).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServerTest, IdentifyNeedsAMapFirstAndTransferNeedsIdentifiedTables) {
  v1::Mission m;
  auto c1 = Ctx();
  grpc::Status st = mission_->IdentifyTables(c1.get(), {}, &m);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
  EXPECT_FALSE(st.error_message().empty());
  // Before any identification: FAILED_PRECONDITION saying what to do, whatever the source.
  for (const char* id : {"", "table-1"}) {
    v1::TransferObjectsRequest req;
    if (*id) req.set_source_table_id(id);
    auto c = Ctx();
    st = mission_->TransferObjects(c.get(), req, &m);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
    EXPECT_NE(st.error_message().find("IdentifyTables"), std::string::npos) << st.error_message();
    EXPECT_NE(st.error_message().find("full_chain"), std::string::npos) << st.error_message();
  }
  v1::ListMissionsResponse list;
  auto c3 = Ctx(false);
  ASSERT_TRUE(mission_->ListMissions(c3.get(), {}, &list).ok());
  EXPECT_EQ(list.missions_size(), 0) << "a refused start queues nothing";
}

TEST_F(ServerTest, TransferObjectsValidatesEveryFieldNamingIt) {
  struct Case {
    const char* name;
    std::function<void(v1::TransferObjectsRequest&)> set;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"unknown source enum", [](auto& r) { r.set_source_kind(static_cast<v1::TableKind>(42)); }, "source_kind"},
      {"source EMPTY", [](auto& r) { r.set_source_kind(v1::EMPTY); }, "source_kind"},
      {"unknown target enum", [](auto& r) { r.set_target_kind(static_cast<v1::TableKind>(-3)); }, "target_kind"},
      {"target EASY", [](auto& r) { r.set_target_kind(v1::EASY); }, "target_kind"},
      {"target HARD", [](auto& r) { r.set_target_kind(v1::HARD); }, "target_kind"},
      {"empty source id", [](auto& r) { r.set_source_table_id(""); }, "source_table_id"},
      {"empty target id", [](auto& r) { r.set_target_table_id(""); }, "target_table_id"},
      {"oversized source id", [](auto& r) { r.set_source_table_id(std::string(65, 't')); }, "source_table_id"},
      {"oversized target id", [](auto& r) { r.set_target_table_id(std::string(1000, 't')); }, "target_table_id"},
      {"oversized request id", [](auto& r) { r.set_request_id(std::string(200, 'r')); }, "request_id"},
  };
  for (const Case& c : cases) {
    for (bool full_chain : {false, true}) {
      v1::TransferObjectsRequest req;
      req.set_full_chain(full_chain);
      c.set(req);
      v1::Mission m;
      auto ctx = Ctx();
      const grpc::Status st = mission_->TransferObjects(ctx.get(), req, &m);
      EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.name << ": " << st.error_message();
      EXPECT_NE(st.error_message().find(c.field), std::string::npos) << c.name << ": " << st.error_message();
    }
  }
  v1::ListMissionsResponse list;
  auto ctx = Ctx(false);
  ASSERT_TRUE(mission_->ListMissions(ctx.get(), {}, &list).ok());
  EXPECT_EQ(list.missions_size(), 0);
}

// With full_chain a fresh house is accepted: the mission explores first (then identifies
// and transfers). request_id makes the start idempotent; another start is ABORTED; a
// cancel during the exploring stage ends it at once.
TEST_F(ServerTest, TransferObjectsFullChainStartsByExploringAndIsExclusive) {
  v1::TransferObjectsRequest req;
  req.set_full_chain(true);
  req.set_request_id("transfer-1");
  req.set_source_kind(v1::HARD);
  v1::Mission m, again;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->TransferObjects(c1.get(), req, &m).ok());
  EXPECT_EQ(m.kind(), v1::TRANSFER_OBJECTS);
  EXPECT_EQ(m.state(), v1::QUEUED);
  EXPECT_EQ(m.request_id(), "transfer-1");
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->TransferObjects(c2.get(), req, &again).ok());
  EXPECT_EQ(again.id(), m.id());
  v1::TransferObjectsRequest other = req;
  other.set_request_id("transfer-2");
  auto c3 = Ctx();
  grpc::Status st = mission_->TransferObjects(c3.get(), other, &again);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::ABORTED) << st.error_message();
  EXPECT_NE(st.error_message().find(m.id()), std::string::npos) << st.error_message();
  auto c4 = Ctx();
  EXPECT_EQ(mission_->Explore(c4.get(), {}, &again).error_code(), grpc::StatusCode::ABORTED);
  // The same request_id for another kind is a mistake.
  v1::ExploreRequest explore;
  explore.set_request_id("transfer-1");
  auto c5 = Ctx();
  EXPECT_EQ(mission_->Explore(c5.get(), explore, &again).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  // The exploring stage shows in the phase, with progress and a moving base.
  v1::Mission now;
  ASSERT_TRUE(WaitFor([&] {
    v1::GetMissionRequest get;
    get.set_id(m.id());
    auto ctx = Ctx(false);
    const v1::RobotState s = State();
    return mission_->GetMission(ctx.get(), get, &now).ok() && now.state() == v1::RUNNING &&
           now.phase().rfind("exploring", 0) == 0 && now.progress().elapsed() > 0.0 &&
           now.progress().fraction() > 0.0 &&
           std::hypot(s.commanded_velocity().forward(), s.commanded_velocity().lateral()) > 0.05;
  }, 60s)) << "phase '" << now.phase() << "' fraction " << now.progress().fraction();
  // Exploring is 3/8 of the chain's fraction.
  EXPECT_LT(now.progress().fraction(), 0.376);

  v1::CancelMissionRequest cancel;
  cancel.set_id(m.id());
  v1::Mission after;
  auto c6 = Ctx();
  ASSERT_TRUE(mission_->CancelMission(c6.get(), cancel, &after).ok());
  EXPECT_EQ(after.state(), v1::CANCELED);
  const v1::RobotState s = State();
  EXPECT_EQ(s.active_mission_id(), "");
  EXPECT_EQ(s.commanded_velocity().forward(), 0.0);
  EXPECT_EQ(s.commanded_velocity().lateral(), 0.0);
  EXPECT_EQ(s.commanded_velocity().yaw_rate(), 0.0);
  // A repeat after the end returns the same, cancelled mission.
  auto c7 = Ctx();
  ASSERT_TRUE(mission_->TransferObjects(c7.get(), req, &again).ok());
  EXPECT_EQ(again.id(), m.id());
  EXPECT_EQ(again.state(), v1::CANCELED);
}

std::vector<autonomy::TableReport> ThreeTables() {
  std::vector<autonomy::TableReport> tables(3);
  const autonomy::TableKind kinds[3] = {autonomy::TableKind::kEmpty, autonomy::TableKind::kEasy,
                                        autonomy::TableKind::kHard};
  for (int i = 0; i < 3; ++i) {
    tables[i].id = "table-" + std::to_string(i + 1);
    tables[i].kind = kinds[i];
    tables[i].confidence = 0.9;
  }
  return tables;
}

TEST(ResolveTransfer, KindsAndIdsAgainstTheIdentification) {
  std::vector<autonomy::TableReport> tables = ThreeTables();
  autonomy::TransferRequest out;
  server::TransferSelection sel;  // EASY -> EMPTY
  ASSERT_TRUE(server::ResolveTransfer(sel, tables, &out).ok());
  EXPECT_EQ(out.source_table_id, "table-2");
  EXPECT_EQ(out.target_table_id, "table-1");
  sel.source_kind = v1::HARD;
  ASSERT_TRUE(server::ResolveTransfer(sel, tables, &out).ok());
  EXPECT_EQ(out.source_table_id, "table-3");
  // An id wins over the kind.
  sel.source_table_id = "table-2";
  ASSERT_TRUE(server::ResolveTransfer(sel, tables, &out).ok());
  EXPECT_EQ(out.source_table_id, "table-2");
  // An unknown id names the field and lists the known ids.
  sel.source_table_id = "table-9";
  grpc::Status st = server::ResolveTransfer(sel, tables, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("source_table_id"), std::string::npos) << st.error_message();
  EXPECT_NE(st.error_message().find("table-3"), std::string::npos) << st.error_message();
  sel = {};
  sel.target_table_id = "nope";
  st = server::ResolveTransfer(sel, tables, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("target_table_id"), std::string::npos) << st.error_message();
  // Source and target the same table.
  sel = {};
  sel.target_table_id = "table-2";
  st = server::ResolveTransfer(sel, tables, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
  // A kind no table has (two tables classified EASY, none HARD): FAILED_PRECONDITION naming
  // the field; the more confident EASY one is the source.
  tables[2].kind = autonomy::TableKind::kEasy;
  tables[2].confidence = 0.95;
  sel = {};
  ASSERT_TRUE(server::ResolveTransfer(sel, tables, &out).ok());
  EXPECT_EQ(out.source_table_id, "table-3");
  sel.source_kind = v1::HARD;
  st = server::ResolveTransfer(sel, tables, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("source_kind"), std::string::npos) << st.error_message();
  // No tables at all.
  st = server::ResolveTransfer({}, {}, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("full_chain"), std::string::npos) << st.error_message();
}

TEST(TransferResult, CountsMovedAndFailed) {
  std::vector<autonomy::ObjectTransferReport> objects(3);
  objects[0] = {1, true, "", 1, std::nullopt, std::nullopt, true};
  objects[1] = {2, false, "out of reach", 0, std::nullopt, std::nullopt, false};
  objects[2] = {3, true, "set down lying", 2, std::nullopt, std::nullopt, false};
  v1::TransferObjectsResult r;
  server::ToProto(objects, &r);
  ASSERT_EQ(r.objects_size(), 3);
  EXPECT_EQ(r.moved(), 2u);
  EXPECT_EQ(r.failed(), 1u);
  EXPECT_EQ(r.standing(), 1u);
  EXPECT_TRUE(r.objects(0).standing());
  EXPECT_FALSE(r.objects(2).standing());
  EXPECT_EQ(r.objects(1).reason(), "out of reach");
  EXPECT_EQ(r.objects(2).attempts(), 2u);
  server::ToProto(objects, &r);  // a refresh replaces, never appends
  EXPECT_EQ(r.objects_size(), 3);
}

TEST(TransferResult, CarriesWhereEachObjectWasSetDown) {
  std::vector<autonomy::ObjectTransferReport> objects(3);
  objects[0] = {1, true, "", 1, std::nullopt, std::nullopt, true};
  objects[0].spot = Eigen::Vector3d(1.25, -0.5, 0.185);
  autonomy::ObservedObjectReport seen;
  seen.center = {1.26, -0.49, 0.245};
  seen.size = {0.05, 0.05, 0.12};
  seen.shape = autonomy::ObjectShapeGuess::kCylinder;
  objects[0].seen = seen;
  objects[1] = {2, false, "released, but the scan does not show it at its spot", 1, std::nullopt, std::nullopt,
                false};
  objects[1].spot = Eigen::Vector3d(1.4, -0.6, 0.185);
  objects[2] = {3, false, "out of reach", 0, std::nullopt, std::nullopt, false};
  v1::TransferObjectsResult r;
  server::ToProto(objects, &r);
  ASSERT_EQ(r.objects_size(), 3);
  ASSERT_TRUE(r.objects(0).has_placed_at());
  EXPECT_DOUBLE_EQ(r.objects(0).placed_at().x(), 1.25);
  EXPECT_DOUBLE_EQ(r.objects(0).placed_at().y(), -0.5);
  EXPECT_DOUBLE_EQ(r.objects(0).placed_at().z(), 0.185);
  ASSERT_TRUE(r.objects(0).has_seen());
  EXPECT_DOUBLE_EQ(r.objects(0).seen().x(), 1.26);
  EXPECT_DOUBLE_EQ(r.objects(0).seen().size().z(), 0.12);
  EXPECT_EQ(r.objects(0).seen().shape(), v1::CYLINDER);
  EXPECT_TRUE(r.objects(1).has_placed_at());
  EXPECT_FALSE(r.objects(1).has_seen());  // the scan saw nothing near its spot
  EXPECT_FALSE(r.objects(2).has_placed_at());  // never picked
  EXPECT_FALSE(r.objects(2).has_seen());
}

// A task whose behaviour needs `ticks` more control ticks after a cancel (arm stowing).
class WindDownTask : public server::MissionTask {
 public:
  explicit WindDownTask(int ticks) : left_(ticks) {}
  void Start(server::MissionContext&, v1::Mission& mission) override { mission.set_phase("working"); }
  server::TaskOutcome Tick(server::MissionContext&, v1::Mission&, autonomy::CommandFrame& command) override {
    command.base.forward = 0.2;
    return server::TaskOutcome::kRunning;
  }
  void Stop(autonomy::Autonomy&) override { stopped_ = true; }
  bool WindingDown(const autonomy::Autonomy&) const override { return stopped_ && left_ > 0; }
  void WindDown(server::MissionContext&, v1::Mission& mission, autonomy::CommandFrame& command) override {
    --left_;
    mission.set_phase("canceling: stowing");
    command.arm_targets = std::array<double, 5>{0.1, 0.2, 0.3, 0.4, 0.5};
    command.base.forward = 0.5;  // the runner keeps the base at rest anyway
  }

 private:
  int left_;
  bool stopped_ = false;
};

// Succeeds at its third tick.
class ThreeTickTask : public server::MissionTask {
 public:
  void Start(server::MissionContext&, v1::Mission&) override {}
  server::TaskOutcome Tick(server::MissionContext&, v1::Mission&, autonomy::CommandFrame&) override {
    return ++ticks_ == 3 ? server::TaskOutcome::kSucceeded : server::TaskOutcome::kRunning;
  }
  void Stop(autonomy::Autonomy&) override {}

 private:
  int ticks_ = 0;
};

TEST(MissionRunnerFinish, BeforeFinishRunsOnceInTheTickTheMissionEndsWhileItIsStillRunning) {
  server::MissionRunner runner;
  autonomy::Autonomy a(autonomy::LocalizationMode::kGpsAlways);
  autonomy::SensorFrame sensors;
  v1::Mission m;
  ASSERT_TRUE(runner.Create(v1::EXPLORE, "", std::make_unique<ThreeTickTask>(), 0.0, &m).ok());
  int calls = 0;
  server::MissionContext ctx{a, sensors, 0.0, [&] { ++calls; }};
  for (int i = 0; i < 2; ++i) {
    runner.Tick(ctx);
    EXPECT_EQ(calls, 0) << i;
  }
  runner.Tick(ctx);
  EXPECT_EQ(calls, 1);
  v1::Mission done;
  ASSERT_TRUE(runner.Get(m.id(), &done).ok());
  EXPECT_EQ(done.state(), v1::SUCCEEDED);
  runner.Tick(ctx);
  EXPECT_EQ(calls, 1);
}

TEST(MissionRunnerCancel, ATaskThatStowsStaysCancelingWithTheBaseAtRest) {
  server::MissionRunner runner;
  autonomy::Autonomy a(autonomy::LocalizationMode::kGpsAlways);
  autonomy::SensorFrame sensors;
  server::MissionContext ctx{a, sensors, 0.0, {}};
  v1::Mission m;
  ASSERT_TRUE(runner.Create(v1::TRANSFER_OBJECTS, "", std::make_unique<WindDownTask>(3), 0.0, &m).ok());
  auto cmd = runner.Tick(ctx);
  ASSERT_TRUE(cmd);
  EXPECT_DOUBLE_EQ(cmd->base.forward, 0.2);
  v1::Mission canceled;
  ASSERT_TRUE(runner.Cancel(m.id(), a, 0.05, "", &canceled).ok());
  EXPECT_EQ(canceled.state(), v1::CANCELING);
  EXPECT_TRUE(runner.has_active());
  v1::Mission other;
  EXPECT_EQ(runner.Create(v1::EXPLORE, "", std::make_unique<WindDownTask>(0), 0.05, &other).error_code(),
            grpc::StatusCode::ABORTED);
  for (int i = 0; i < 3; ++i) {
    cmd = runner.Tick(ctx);
    ASSERT_TRUE(cmd) << i;
    EXPECT_EQ(cmd->base.forward, 0.0) << i;
    ASSERT_TRUE(cmd->arm_targets) << i;
    ASSERT_TRUE(runner.Get(m.id(), &canceled).ok());
    if (i < 2) {
      EXPECT_EQ(canceled.state(), v1::CANCELING) << i;
      EXPECT_EQ(canceled.phase(), "canceling: stowing");
    }
  }
  EXPECT_EQ(canceled.state(), v1::CANCELED);
  EXPECT_FALSE(runner.has_active());
  // A task with nothing to wind down is CANCELED in the cancel call itself.
  ASSERT_TRUE(runner.Create(v1::EXPLORE, "", std::make_unique<WindDownTask>(0), 0.2, &m).ok());
  runner.Tick(ctx);
  ASSERT_TRUE(runner.Cancel(m.id(), a, 0.25, "", &canceled).ok());
  EXPECT_EQ(canceled.state(), v1::CANCELED);
}

TEST_F(ServerTest, ClosingAWatchDoesNotCancelAndWaitMissionTimesOut) {
  SetSpeed(1.0);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), {}, &m).ok());
  {
    v1::WatchMissionRequest watch;
    watch.set_id(m.id());
    auto wctx = Ctx(false);
    auto reader = mission_->WatchMission(wctx.get(), watch);
    v1::Mission first;
    ASSERT_TRUE(reader->Read(&first));
    EXPECT_EQ(first.id(), m.id());
    wctx->TryCancel();
    reader->Finish();
  }
  std::this_thread::sleep_for(300ms);
  v1::WaitMissionRequest wait;
  wait.set_id(m.id());
  wait.set_timeout(0.3);
  v1::Mission now;
  auto c2 = Ctx(false);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(mission_->WaitMission(c2.get(), wait, &now).ok());
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(now.state(), v1::RUNNING);
  EXPECT_GT(waited, 0.2);
  EXPECT_LT(waited, 2.0);
  wait.set_timeout(-1);
  auto c3 = Ctx(false);
  EXPECT_EQ(mission_->WaitMission(c3.get(), wait, &now).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServerTest, ExploreIsWiredToTheAutonomyAndCancels) {
  v1::ExploreRequest req;
  req.set_request_id("explore-1");
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->Explore(c1.get(), req, &m).ok());
  EXPECT_EQ(m.kind(), v1::EXPLORE);
  ASSERT_TRUE(WaitFor([&] {
    v1::GetMissionRequest get;
    get.set_id(m.id());
    v1::Mission now;
    auto ctx = Ctx(false);
    return mission_->GetMission(ctx.get(), get, &now).ok() && now.state() != v1::QUEUED;
  }, 10s));
  // While it runs: the same request_id returns it, a second mission is ABORTED.
  v1::Mission again;
  auto c3 = Ctx();
  ASSERT_TRUE(mission_->Explore(c3.get(), req, &again).ok());
  EXPECT_EQ(again.id(), m.id());
  v1::ExploreRequest other;
  other.set_request_id("explore-2");
  auto c4 = Ctx();
  EXPECT_EQ(mission_->Explore(c4.get(), other, &again).error_code(), grpc::StatusCode::ABORTED);
  // Progress reaches the mission record: the map grows, the robot drives.
  ASSERT_TRUE(WaitFor([&] {
    v1::GetMissionRequest get;
    get.set_id(m.id());
    v1::Mission now;
    auto ctx = Ctx(false);
    const v1::RobotState s = State();
    return mission_->GetMission(ctx.get(), get, &now).ok() && now.progress().coverage() > 5.0 &&
           now.progress().elapsed() > 0.0 && !now.phase().empty() &&
           std::hypot(s.commanded_velocity().forward(), s.commanded_velocity().lateral()) > 0.05;
  }, 60s));
  v1::CancelMissionRequest cancel;
  cancel.set_id(m.id());
  v1::Mission after;
  auto c2 = Ctx();
  ASSERT_TRUE(mission_->CancelMission(c2.get(), cancel, &after).ok());
  EXPECT_EQ(after.state(), v1::CANCELED);
  // Cancel stops the base at once: the very next read shows no mission and a zero command.
  const v1::RobotState s = State();
  EXPECT_EQ(s.active_mission_id(), "");
  EXPECT_EQ(s.commanded_velocity().forward(), 0.0);
  EXPECT_EQ(s.commanded_velocity().lateral(), 0.0);
  EXPECT_EQ(s.commanded_velocity().yaw_rate(), 0.0);
  EXPECT_EQ(Status().active_mission_id(), "");
}

TEST_F(ServerTest, PhysicsDivergenceFailsTheMissionAndResetRecovers) {
  SetSpeed(1.0);
  v1::Mission m;
  auto c1 = Ctx();
  ASSERT_TRUE(mission_->ScriptedDrive(c1.get(), {}, &m).ok());
  ASSERT_TRUE(WaitFor([&] { return State().active_mission_id() == m.id(); }, 5s));
  ASSERT_TRUE(app_->runner()
                  .WithWorld([](sim::World& world) {
                    mjData* d = world.mutable_data();
                    d->qvel[0] = std::numeric_limits<double>::quiet_NaN();
                  })
                  .ok());
  v1::Mission failed = WaitTerminal(m.id(), 10);
  EXPECT_EQ(failed.state(), v1::FAILED);
  EXPECT_NE(failed.error().find("diverged"), std::string::npos) << failed.error();
  ASSERT_TRUE(WaitFor([&] { return Status().diverged(); }, 5s));
  v1::Mission next;
  auto c2 = Ctx();
  EXPECT_EQ(mission_->ScriptedDrive(c2.get(), {}, &next).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  v1::ResetResponse resp;
  auto c3 = Ctx(true, 60);
  ASSERT_TRUE(sim_->Reset(c3.get(), {}, &resp).ok());
  EXPECT_FALSE(resp.status().diverged());
  auto c4 = Ctx();
  EXPECT_TRUE(mission_->ScriptedDrive(c4.get(), {}, &next).ok());
}

}  // namespace
}  // namespace youbot::test
