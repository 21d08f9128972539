#include "clients/cpp/youbotctl/format.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <vector>

namespace youbot::ctl {
namespace {

std::string Joined(const google::protobuf::RepeatedField<double>& values) {
  std::string out;
  for (double v : values) out += Fmt(out.empty() ? "%.3f" : " %.3f", v);
  return out.empty() ? "-" : out;
}

std::string TableLine(const v1::TableObservation& table) {
  return Fmt("  %-8s %-6s x=%.3f y=%.3f r=%.3f confidence=%.2f objects=%d\n",
             table.id().c_str(), v1::TableKind_Name(table.kind()).c_str(), table.x(), table.y(),
             table.radius(), table.confidence(), table.objects_size());
}

}  // namespace

std::string Fmt(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  int size = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  if (size > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

bool IsTerminal(v1::MissionState state) {
  return state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELED;
}

std::string FormatPose(const v1::Pose2D& pose) {
  return Fmt("x=%.3f y=%.3f yaw=%.3f", pose.x(), pose.y(), pose.yaw());
}

std::string FormatTwist(const v1::Twist2D& twist) {
  return Fmt("fwd=%.3f lat=%.3f yaw=%.3f", twist.forward(), twist.lateral(), twist.yaw_rate());
}

std::string FormatAck(const v1::CommandAck& ack) {
  return Fmt("ok sim_time=%.3f%s%s", ack.sim_time(), ack.message().empty() ? "" : " ",
             ack.message().c_str());
}

std::string FormatState(const v1::RobotState& s) {
  std::string out;
  out += Fmt("sim_time      %.3f s\n", s.sim_time());
  out += "pose          " + FormatPose(s.estimated_pose()) + "  (estimated, map frame)\n";
  out += "commanded     " + FormatTwist(s.commanded_velocity()) + "\n";
  out += "measured      " + FormatTwist(s.measured_velocity()) + "\n";
  out += "wheels        " + Joined(s.wheel_angles()) + "\n";
  out += "arm           " + Joined(s.arm_joints()) + "\n";
  out += "arm_targets   " + Joined(s.arm_targets()) + "\n";
  out += Fmt("gripper       %s, opening %.4f m\n", s.gripper_closed() ? "closed" : "open",
             s.gripper_opening());
  out += Fmt("casing_pan    %.3f rad\n", s.casing_pan());
  out += Fmt("estop         %s%s%s\n", s.emergency_stopped() ? "LATCHED" : "no",
             s.emergency_reason().empty() ? "" : ": ", s.emergency_reason().c_str());
  out += "mode          " + v1::LocalizationMode_Name(s.localization_mode()) + "\n";
  out += "mission       " + (s.active_mission_id().empty() ? "-" : s.active_mission_id()) +
         (s.manual_control() ? "  (manual control)" : "") + "\n";
  out += Fmt("lidar         %d rays\n", s.scan().ranges_size());
  out += Fmt("rtf           %.2f  (autonomy tick %.2f ms)\n", s.real_time_factor(),
             s.autonomy_tick_ms());
  return out;
}

std::string FormatStateLine(const v1::RobotState& s) {
  return Fmt("t=%.3f ", s.sim_time()) + FormatPose(s.estimated_pose()) + " v=(" +
         FormatTwist(s.measured_velocity()) + ")" + (s.emergency_stopped() ? " ESTOP" : "") +
         (s.active_mission_id().empty() ? "" : " mission=" + s.active_mission_id());
}

std::string FormatStatus(const v1::SimulationStatus& s) {
  std::string out;
  out += Fmt("sim_time      %.3f s\n", s.sim_time());
  out += Fmt("speed         %.2f%s  (measured rtf %.2f)\n", s.speed(),
             s.speed() == 0 ? " (as fast as possible)" : "", s.real_time_factor());
  out += Fmt("paused        %s\n", s.paused() ? "yes" : "no");
  out += "scenario      " + s.scenario_name() + "\n";
  out += "mode          " + v1::LocalizationMode_Name(s.localization_mode()) + "\n";
  const auto& n = s.noise();
  out += Fmt("noise         lidar %.4f m, wheel slip %.4f, depth %.4f m, seed %u\n",
             n.lidar_range_stddev(), n.wheel_slip(), n.depth_stddev(), n.seed());
  out += Fmt("reset_count   %llu\n", static_cast<unsigned long long>(s.reset_count()));
  out += Fmt("autonomy      tick %.2f ms, p99 %.2f ms\n", s.autonomy_tick_ms(),
             s.autonomy_tick_p99_ms());
  out += Fmt("estop         %s\n", s.emergency_stopped() ? "LATCHED" : "no");
  out += "mission       " + (s.active_mission_id().empty() ? "-" : s.active_mission_id()) + "\n";
  out += Fmt("viewers       %u\n", s.viewers());
  if (s.diverged()) out += "DIVERGED      " + s.divergence_reason() + "\n";
  return out;
}

std::string FormatTruth(const v1::GroundTruth& t) {
  std::string out;
  out += Fmt("sim_time        %.3f s\n", t.sim_time());
  out += "robot_pose      " + FormatPose(t.robot_pose()) + "  (true, world frame)\n";
  out += "estimated_pose  " + FormatPose(t.estimated_pose()) + "  (map frame)\n";
  out += "map_origin      " + FormatPose(t.map_origin_in_world()) + "  (in world)\n";
  out += Fmt("error           position %.4f m, heading %.4f rad\n", t.position_error(),
             t.heading_error());
  out += Fmt("wall_contacts   %llu  (%llu steps)\n",
             static_cast<unsigned long long>(t.wall_contacts()),
             static_cast<unsigned long long>(t.contact_steps()));
  out += Fmt("tables          %d\n", t.tables_size());
  for (const auto& table : t.tables()) {
    out += Fmt("  %-10s %-6s x=%.3f y=%.3f r=%.3f h=%.3f\n", table.name().c_str(),
               v1::TableKind_Name(table.kind()).c_str(), table.x(), table.y(), table.radius(),
               table.height());
  }
  out += Fmt("objects         %d\n", t.objects_size());
  for (const auto& o : t.objects()) {
    const auto& p = o.pose().position();
    out += Fmt("  %-10s %-8s at (%.3f, %.3f, %.3f) tilt %.3f  %s\n", o.name().c_str(),
               v1::ObjectShape_Name(o.shape()).c_str(), p.x(), p.y(), p.z(), o.tilt(),
               o.on_floor() ? "ON FLOOR"
               : o.on_table().empty() ? "-"
                                      : ("on " + o.on_table()).c_str());
  }
  return out;
}

std::string FormatMissionLine(const v1::Mission& m) {
  std::string out = Fmt("%s %s %s", m.id().c_str(), v1::MissionKind_Name(m.kind()).c_str(),
                        v1::MissionState_Name(m.state()).c_str());
  if (!m.phase().empty()) out += " phase=" + m.phase();
  out += Fmt(" progress=%.1f%%", 100.0 * m.progress().fraction());
  if (!m.error().empty()) out += " error=\"" + m.error() + "\"";
  return out;
}

std::string FormatMission(const v1::Mission& m) {
  const auto& p = m.progress();
  std::string out;
  out += "id            " + m.id() + "\n";
  out += "kind          " + v1::MissionKind_Name(m.kind()) + "\n";
  out += "state         " + v1::MissionState_Name(m.state()) + "\n";
  if (!m.phase().empty()) out += "phase         " + m.phase() + "\n";
  if (!m.request_id().empty()) out += "request_id    " + m.request_id() + "\n";
  out += Fmt("progress      %.1f%%  coverage %.1f m2  distance %.2f m  frontiers %u  "
             "elapsed %.1f s\n",
             100.0 * p.fraction(), p.coverage(), p.distance_travelled(), p.frontier_count(),
             p.elapsed());
  if (p.item_count() > 0) {
    out += Fmt("item          %u of %u, attempt %u\n", p.item(), p.item_count(), p.attempts());
  }
  if (!p.detail().empty()) out += "detail        " + p.detail() + "\n";
  out += Fmt("created       %.3f s", m.created_sim_time());
  if (IsTerminal(m.state())) out += Fmt(", finished %.3f s", m.finished_sim_time());
  out += "\n";
  if (!m.error().empty()) out += "error         " + m.error() + "\n";
  switch (m.result_case()) {
    case v1::Mission::kExplore:
      out += Fmt("result        map version %llu, explored %.1f m2, path %.2f m, %.1f s\n",
                 static_cast<unsigned long long>(m.explore().map_version()),
                 m.explore().explored_area(), m.explore().path_length(),
                 m.explore().duration());
      break;
    case v1::Mission::kIdentifyTables:
      out += Fmt("result        %d tables\n", m.identify_tables().tables_size());
      for (const auto& table : m.identify_tables().tables()) out += TableLine(table);
      break;
    case v1::Mission::kTransferObjects:
      out += Fmt("result        %u moved (%u standing), %u failed\n", m.transfer_objects().moved(),
                 m.transfer_objects().standing(), m.transfer_objects().failed());
      for (const auto& o : m.transfer_objects().objects()) {
        out += Fmt("  object %u: %s after %u attempts%s%s\n", o.index(),
                   o.moved() ? (o.standing() ? "moved, standing" : "moved, lying") : "NOT moved", o.attempts(),
                   o.reason().empty() ? "" : ", ", o.reason().c_str());
      }
      break;
    case v1::Mission::RESULT_NOT_SET:
      break;
  }
  return out;
}

std::string FormatProgress(const v1::Mission& m) {
  constexpr int kWidth = 20;
  const auto& p = m.progress();
  double fraction = std::clamp(p.fraction(), 0.0, 1.0);
  int filled = static_cast<int>(fraction * kWidth + 0.5);
  std::string bar(kWidth + 2, '.');
  bar.front() = '[';
  bar.back() = ']';
  std::fill_n(bar.begin() + 1, filled, '#');
  std::string out = Fmt("%s %5.1f%% %s", bar.c_str(), 100.0 * fraction,
                        v1::MissionState_Name(m.state()).c_str());
  if (!m.phase().empty()) out += " " + m.phase();
  out += Fmt("  coverage %.1f m2  frontiers %u  distance %.1f m  %.1f s", p.coverage(),
             p.frontier_count(), p.distance_travelled(), p.elapsed());
  if (p.item_count() > 0) out += Fmt("  item %u/%u", p.item(), p.item_count());
  return out;
}

std::string FormatMap(const v1::MapSnapshot& map) {
  const auto& grid = map.grid();
  size_t unknown = 0, free_cells = 0, occupied = 0;
  for (char c : grid.data()) {
    auto v = static_cast<signed char>(c);
    if (v < 0) {
      ++unknown;
    } else if (v >= 50) {
      ++occupied;
    } else {
      ++free_cells;
    }
  }
  double cell_area = grid.resolution() * grid.resolution();
  std::string out;
  out += Fmt("version       %llu\n", static_cast<unsigned long long>(map.version()));
  out += Fmt("sim_time      %.3f s\n", map.sim_time());
  out += Fmt("grid          %u x %u cells at %.3f m, origin %s\n", grid.width(), grid.height(),
             grid.resolution(), FormatPose(grid.origin()).c_str());
  out += Fmt("cells         %zu free (%.1f m2), %zu occupied, %zu unknown\n", free_cells,
             free_cells * cell_area, occupied, unknown);
  out += "robot_pose    " + FormatPose(map.robot_pose()) + "\n";
  out += Fmt("path          %d points\n", map.path_size());
  if (map.goal_valid()) out += Fmt("goal          x=%.3f y=%.3f\n", map.goal().x(), map.goal().y());
  out += Fmt("frontiers     %d\n", map.frontiers_size());
  out += Fmt("tables        %d\n", map.tables_size());
  for (const auto& table : map.tables()) out += TableLine(table);
  return out;
}

std::string FormatTables(const v1::ListTablesResponse& tables) {
  std::string out = Fmt("%d tables\n", tables.tables_size());
  for (const auto& table : tables.tables()) out += TableLine(table);
  return out;
}

}  // namespace youbot::ctl
