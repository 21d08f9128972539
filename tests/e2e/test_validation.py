"""End-to-end: every request field with a bad value (NaN, inf, out of range, unknown enum,
oversized string, malformed scenario) gets INVALID_ARGUMENT from the real server, with a
message that names the field, and changes nothing. Requests go through the raw stubs so
that no client-side check hides the server's answer."""

from __future__ import annotations

import math
import unittest

import grpc

from harness import ServerCase
from youbot_client import common_pb2, map_pb2, mission_pb2, robot_pb2, simulation_pb2

NAN, INF = math.nan, math.inf
MAX_SCENARIO_BYTES = 4 << 20


def vel(forward=0.0, lateral=0.0, yaw_rate=0.0):
    return robot_pb2.SetBaseVelocityRequest(
        velocity=common_pb2.Twist2D(forward=forward, lateral=lateral, yaw_rate=yaw_rate))


def noise(**kw):
    return simulation_pb2.ResetRequest(noise=common_pb2.NoiseConfig(**kw))


class ValidationE2E(ServerCase):
    SERVER_ARGS = {"speed": 0}

    def cases(self):
        c = self.client
        r, s, m, mp = c.robot, c.sim, c.missions, c.maps
        long_id = "x" * 129
        return [
            # (rpc, request, the field the message must name)
            (r.SetBaseVelocity, vel(forward=NAN), "velocity.forward"),
            (r.SetBaseVelocity, vel(forward=INF), "velocity.forward"),
            (r.SetBaseVelocity, vel(forward=-0.81), "velocity.forward"),
            (r.SetBaseVelocity, vel(lateral=-INF), "velocity.lateral"),
            (r.SetBaseVelocity, vel(lateral=0.9), "velocity.lateral"),
            (r.SetBaseVelocity, vel(yaw_rate=NAN), "velocity.yaw_rate"),
            (r.SetBaseVelocity, vel(yaw_rate=2.5), "velocity.yaw_rate"),
            (r.SetArmJoints, robot_pb2.SetArmJointsRequest(positions=[0, 0, 0, 0]), "positions"),
            (r.SetArmJoints, robot_pb2.SetArmJointsRequest(positions=[0, NAN, 0, 0, 0]), "positions[1]"),
            (r.SetArmJoints, robot_pb2.SetArmJointsRequest(positions=[3.2, 0, 0, 0, 0]), "positions[0]"),
            (r.SetArmJoints, robot_pb2.SetArmJointsRequest(positions=[0, 0, 0, 0, INF]), "positions[4]"),
            (r.SetCasingPan, robot_pb2.SetCasingPanRequest(pan=NAN), "pan"),
            (r.SetCasingPan, robot_pb2.SetCasingPanRequest(pan=3.5), "pan"),
            (s.SetSpeed, simulation_pb2.SetSpeedRequest(speed=NAN), "speed"),
            (s.SetSpeed, simulation_pb2.SetSpeedRequest(speed=-1), "speed"),
            (s.SetSpeed, simulation_pb2.SetSpeedRequest(speed=1e4), "speed"),
            (s.Reset, simulation_pb2.ResetRequest(localization_mode=99), "localization_mode"),
            (s.Reset, noise(lidar_range_stddev=NAN), "noise.lidar_range_stddev"),
            (s.Reset, noise(lidar_range_stddev=2.0), "noise.lidar_range_stddev"),
            (s.Reset, noise(wheel_slip=-0.1), "noise.wheel_slip"),
            (s.Reset, noise(depth_stddev=INF), "noise.depth_stddev"),
            (s.Reset, simulation_pb2.ResetRequest(scenario_json="{not json"), "scenario_json"),
            (s.Reset, simulation_pb2.ResetRequest(scenario_json='{"walls": 3}'), "scenario_json"),
            (s.Reset, simulation_pb2.ResetRequest(scenario_json=" " * (MAX_SCENARIO_BYTES + 1)), "scenario_json"),
            (s.Reset, simulation_pb2.ResetRequest(scenario_path=""), "scenario_path"),
            (s.Reset, simulation_pb2.ResetRequest(scenario_path="/" + "a" * 5000), "scenario_path"),
            (s.Reset, simulation_pb2.ResetRequest(default_house=False), "default_house"),
            (m.Explore, mission_pb2.ExploreRequest(max_duration=NAN), "max_duration"),
            (m.Explore, mission_pb2.ExploreRequest(max_duration=-1), "max_duration"),
            (m.Explore, mission_pb2.ExploreRequest(request_id=long_id), "request_id"),
            (m.IdentifyTables, mission_pb2.IdentifyTablesRequest(request_id=long_id), "request_id"),
            (m.ScriptedDrive, mission_pb2.ScriptedDriveRequest(speed_scale=1.5), "speed_scale"),
            (m.ScriptedDrive, mission_pb2.ScriptedDriveRequest(speed_scale=NAN), "speed_scale"),
            (m.ScriptedDrive, mission_pb2.ScriptedDriveRequest(request_id=long_id), "request_id"),
            (m.GetMission, mission_pb2.GetMissionRequest(id=""), "id"),
            (m.GetMission, mission_pb2.GetMissionRequest(id=long_id), "id"),
            (m.CancelMission, mission_pb2.CancelMissionRequest(id=""), "id"),
            (m.WaitMission, mission_pb2.WaitMissionRequest(id=""), "id"),
            (m.WaitMission, mission_pb2.WaitMissionRequest(id="x", timeout=NAN), "timeout"),
            (m.WaitMission, mission_pb2.WaitMissionRequest(id="x", timeout=-1), "timeout"),
            (mp.ExportMap, map_pb2.ExportMapRequest(format=99), "format"),
            (mp.ExportMap, map_pb2.ExportMapRequest(name="../etc"), "name"),
            (mp.ExportMap, map_pb2.ExportMapRequest(name="a/b"), "name"),
            (mp.ExportMap, map_pb2.ExportMapRequest(name="n" * 65), "name"),
            (r.StreamState, robot_pb2.StreamStateRequest(max_rate_hz=NAN), "max_rate_hz"),
            (r.StreamState, robot_pb2.StreamStateRequest(max_rate_hz=-1), "max_rate_hz"),
            (mp.StreamMap, map_pb2.StreamMapRequest(max_rate_hz=INF), "max_rate_hz"),
            (mp.StreamMap, map_pb2.StreamMapRequest(max_rate_hz=-0.5), "max_rate_hz"),
        ]

    def call(self, rpc, req):
        """Returns (code, details) of one call; streams are read to their first answer."""
        try:
            resp = rpc(req, timeout=30)
            if hasattr(resp, "__iter__") and not hasattr(resp, "ListFields"):
                it = iter(resp)
                try:
                    next(it)
                finally:
                    resp.cancel()
            return grpc.StatusCode.OK, ""
        except grpc.RpcError as e:
            return e.code(), e.details() or ""

    def test_every_bad_field_is_invalid_argument_naming_the_field(self):
        before = self.client.status()
        failures = []
        cases = self.cases()
        for rpc, req, field in cases:
            code, details = self.call(rpc, req)
            name = getattr(rpc, "_method", b"?")
            name = name.decode() if isinstance(name, bytes) else str(name)
            if code != grpc.StatusCode.INVALID_ARGUMENT:
                failures.append(f"{name} ({field}): {code.name} {details!r}")
            elif field not in details:
                failures.append(f"{name}: message {details!r} does not name {field!r}")
        self.assertEqual(failures, [], f"{len(failures)} of {len(cases)} cases")
        # None of them changed the world: same build, no mission, the robot at rest.
        after = self.client.status()
        self.assertEqual(after.reset_count, before.reset_count)
        self.assertEqual(after.speed, before.speed)
        self.assertEqual(self.client.state().active_mission_id, "")
        self.assertEqual(self.client.list_missions(), [])
        self.assertEqual(self.client.ground_truth().wall_contacts, 0)

    def test_an_oversized_estop_reason_is_cut_not_refused(self):
        ack = self.client.robot.EmergencyStop(robot_pb2.EmergencyStopRequest(reason="r" * 100000), timeout=10)
        try:
            self.assertGreaterEqual(ack.sim_time, 0)
            s = self.client.state()
            self.assertTrue(s.emergency_stopped)
            self.assertLessEqual(len(s.emergency_reason), 1024)
        finally:
            self.client.release_estop()
        self.assertFalse(self.client.state().emergency_stopped)

    def test_the_server_keeps_serving_after_bad_input(self):
        for rpc, req, _field in self.cases()[:10]:
            self.call(rpc, req)
        self.assertEqual(self.client.health(), "SERVING")
        ack = self.client.set_velocity(0.1, 0, 0)
        self.assertGreaterEqual(ack.sim_time, 0)
        self.client.stop()


if __name__ == "__main__":
    unittest.main()
