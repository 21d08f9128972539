"""End-to-end: one youbot-server at --speed 0 (as fast as possible), driven through the
Python client and its CLI the way a remote user drives it. Outcomes are checked through
GetState and GetGroundTruth."""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
import unittest

import grpc

from harness import ServerCase, run_cli, try_map, wait_until
from youbot_client import YoubotError


def cli_json(server, *args, token=None):
    r = run_cli(server.target, "--json", *args, token=token)
    if r.returncode != 0:
        raise AssertionError(f"youbot {' '.join(args)} exited {r.returncode}:\n{r.stderr}{r.stdout}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def planar_distance(a, b) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


class ApiE2E(ServerCase):
    """Every test starts on a clean default house without a latched e-stop."""

    SERVER_ARGS = {"speed": 0}

    def wait_sim_time(self, at_least: float, timeout: float = 30.0):
        return wait_until(lambda: self.client.state().sim_time >= at_least, timeout, what=f"sim time >= {at_least}")

    # -- health and reads ------------------------------------------------------------------

    def test_health_is_serving(self):
        self.assertEqual(self.client.health(), "SERVING")
        r = run_cli(self.server.target, "health")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("SERVING", r.stdout)

    def test_get_state_reports_a_live_robot(self):
        self.wait_sim_time(1.0)
        s1 = self.client.state()
        time.sleep(0.3)
        s2 = self.client.state()
        self.assertGreater(s2.sim_time, s1.sim_time, "sim time must advance at --speed 0")
        self.assertFalse(s2.emergency_stopped)
        scan = s2.scan
        self.assertEqual(len(scan.ranges), 684, "Hokuyo: 684 rays")
        self.assertAlmostEqual(scan.range_max, 5.0, places=3)
        fov = scan.angle_increment * (len(scan.ranges) - 1)
        self.assertAlmostEqual(math.degrees(fov), 240.0, delta=1.0)
        hits = [r for r in scan.ranges if r < scan.range_max]
        self.assertGreater(len(hits), 50, "the house's walls must show in the scan")
        self.assertTrue(all(r > 0 for r in hits))
        self.assertEqual(len(s2.arm_joints), 5)
        self.assertEqual(len(s2.wheel_angles), 4)
        # The CLI reads the same state.
        d = cli_json(self.server, "state")
        self.assertIn("estimated_pose", d)
        self.assertFalse(d["emergency_stopped"])
        self.assertGreaterEqual(d["sim_time"], s2.sim_time)

    def test_status_and_ground_truth(self):
        st = self.client.status()
        self.assertEqual(st.speed, 0.0)
        self.assertTrue(st.scenario_name)
        self.assertFalse(st.diverged)
        truth = self.client.ground_truth()
        self.assertEqual(len(truth.tables), 3, "always three tables")
        self.assertEqual(sorted(t.kind for t in truth.tables), [1, 2, 3], "one EMPTY, one EASY, one HARD")
        for t in truth.tables:
            self.assertAlmostEqual(t.radius, 0.40, delta=0.01)
        self.assertEqual(truth.wall_contacts, 0, "a fresh house starts without contacts")
        d = cli_json(self.server, "truth")
        self.assertEqual(len(d["tables"]), 3)

    # -- reset -----------------------------------------------------------------------------

    def test_reset_by_seed_builds_a_new_house(self):
        before = self.client.status()
        default_tables = sorted((round(t.x, 2), round(t.y, 2)) for t in self.client.ground_truth().tables)
        d = cli_json(self.server, "reset", "--seed", "7")
        self.assertEqual(int(d["reset_count"]), before.reset_count + 1)
        self.assertLess(float(d.get("sim_time", 0.0)), 1.0, "a reset restarts sim time")
        truth = self.client.ground_truth()
        self.assertEqual(len(truth.tables), 3)
        seeded = sorted((round(t.x, 2), round(t.y, 2)) for t in truth.tables)
        self.assertNotEqual(seeded, default_tables, "seed 7 must not be the default house")
        # Same seed, same house.
        self.client.reset(seed=7)
        again = sorted((round(t.x, 2), round(t.y, 2)) for t in self.client.ground_truth().tables)
        self.assertEqual(again, seeded)
        # Back to the default house.
        self.client.reset()
        back = sorted((round(t.x, 2), round(t.y, 2)) for t in self.client.ground_truth().tables)
        self.assertEqual(back, default_tables)

    def test_reset_with_mode(self):
        st = self.client.reset(mode="NONE")
        self.assertEqual(st.localization_mode, 3)
        self.assertEqual(self.client.state().localization_mode, 3)
        st = self.client.reset(mode="GPS_ALWAYS")
        self.assertEqual(st.localization_mode, 1)

    # -- driving ---------------------------------------------------------------------------

    def real_time(self):
        """Real-time speed for a test whose commands last a wall-clock time (drive -d)."""
        self.client.set_speed(1)
        self.addCleanup(self.client.set_speed, 0)

    def test_cli_drive_moves_the_true_pose(self):
        self.real_time()
        self.wait_sim_time(0.5)
        t0 = self.client.ground_truth()
        r = run_cli(self.server.target, "drive", "--forward", "0.2", "--duration", "0.6")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("drive: ok", r.stdout)
        # The CLI stops the base at the end; wait for it to settle, then measure.
        wait_until(lambda: abs(self.client.state().measured_velocity.forward) < 0.02, 10, what="the base to stop")
        t1 = self.client.ground_truth()
        moved = planar_distance(t0.robot_pose, t1.robot_pose)
        self.assertGreater(moved, 0.05, f"robot moved only {moved:.3f} m")
        heading = (math.cos(t0.robot_pose.yaw), math.sin(t0.robot_pose.yaw))
        step = ((t1.robot_pose.x - t0.robot_pose.x) / moved, (t1.robot_pose.y - t0.robot_pose.y) / moved)
        self.assertGreater(heading[0] * step[0] + heading[1] * step[1], 0.8, "forward must move along the heading")
        # Stopped: the pose stays put.
        time.sleep(0.3)
        t2 = self.client.ground_truth()
        self.assertLess(planar_distance(t1.robot_pose, t2.robot_pose), 0.02)

    def test_cli_turn_changes_the_true_heading(self):
        self.real_time()
        t0 = self.client.ground_truth()
        r = run_cli(self.server.target, "drive", "--yaw-rate", "0.5", "--duration", "0.6")
        self.assertEqual(r.returncode, 0, r.stderr)
        wait_until(lambda: abs(self.client.state().measured_velocity.yaw_rate) < 0.02, 10, what="the turn to stop")
        t1 = self.client.ground_truth()
        dyaw = math.atan2(math.sin(t1.robot_pose.yaw - t0.robot_pose.yaw), math.cos(t1.robot_pose.yaw - t0.robot_pose.yaw))
        self.assertGreater(dyaw, 0.05, f"yaw changed by {dyaw:.3f} rad, counter-clockwise expected")
        self.assertLess(planar_distance(t0.robot_pose, t1.robot_pose), 0.1, "a turn on the spot")

    def test_dead_man_stops_the_base(self):
        self.client.set_velocity(forward=0.2)
        wait_until(lambda: self.client.state().measured_velocity.forward > 0.05, 10, what="the base to move")
        # No more commands: the base must stop by itself.
        wait_until(lambda: abs(self.client.state().measured_velocity.forward) < 0.01, 10,
                   what="the dead-man timeout to stop the base")
        p1 = self.client.ground_truth().robot_pose
        time.sleep(0.3)
        p2 = self.client.ground_truth().robot_pose
        self.assertLess(planar_distance(p1, p2), 0.01)

    # -- e-stop ----------------------------------------------------------------------------

    def test_estop_latches_and_release_clears(self):
        r = run_cli(self.server.target, "estop", "--reason", "e2e test")
        self.assertEqual(r.returncode, 0, r.stderr)
        s = self.client.state()
        self.assertTrue(s.emergency_stopped)
        self.assertIn("e2e test", s.emergency_reason)
        # Driving while stopped is refused (or at least does not move the robot).
        p0 = self.client.ground_truth().robot_pose
        refused = None
        try:
            self.client.drive(forward=0.3, duration=0.4)
        except YoubotError as e:
            refused = e
        if refused is not None:
            self.assertEqual(refused.code, grpc.StatusCode.FAILED_PRECONDITION, str(refused))
        p1 = self.client.ground_truth().robot_pose
        self.assertLess(planar_distance(p0, p1), 0.01, "an e-stopped robot must not move")
        self.assertTrue(cli_json(self.server, "state")["emergency_stopped"])
        r = run_cli(self.server.target, "release")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(self.client.state().emergency_stopped)

    # -- bad input -------------------------------------------------------------------------

    def test_bad_input_gets_invalid_argument(self):
        r = run_cli(self.server.target, "drive", "--forward", "5", "--duration", "0.2")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("INVALID_ARGUMENT", r.stderr)
        with self.assertRaises(YoubotError) as cm:
            self.client.set_velocity(forward=float("nan"))
        self.assertEqual(cm.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        with self.assertRaises(YoubotError) as cm:
            self.client.set_arm([0.0, 0.0, 0.0])
        self.assertEqual(cm.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        with self.assertRaises(YoubotError) as cm:
            self.client.set_speed(-1)
        self.assertEqual(cm.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        with self.assertRaises(YoubotError) as cm:
            self.client.reset(scenario='{"walls": "not a list"}')
        self.assertEqual(cm.exception.code, grpc.StatusCode.INVALID_ARGUMENT)

    def test_unknown_mission_is_not_found(self):
        r = run_cli(self.server.target, "mission", "get", "no-such-mission")
        self.assertEqual(r.returncode, 1)
        self.assertIn("NOT_FOUND", r.stderr)

    # -- map -------------------------------------------------------------------------------

    def test_map_streams_and_exports(self):
        self.wait_sim_time(1.0)
        m = wait_until(lambda: try_map(self.client), 30, what="a first map")
        self.assertGreater(m.width, 0)
        self.assertEqual(m.grid.shape, (m.height, m.width))
        self.assertGreater(m.resolution, 0)
        self.assertGreater(int((m.grid >= 0).sum()), 100, "the first scans must mark cells known")
        self.assertGreater(int(m.occupied().sum()), 10, "walls must show as occupied")
        with tempfile.TemporaryDirectory() as d:
            r = run_cli(self.server.target, "map", "export", os.path.join(d, "house.pgm"))
            self.assertEqual(r.returncode, 0, r.stderr)
            pgm, yaml = os.path.join(d, "house.pgm"), os.path.join(d, "house.yaml")
            self.assertTrue(os.path.exists(pgm), os.listdir(d))
            self.assertTrue(os.path.exists(yaml), os.listdir(d))
            with open(pgm, "rb") as f:
                self.assertEqual(f.read(2), b"P5")
            with open(yaml) as f:
                text = f.read()
            self.assertIn("resolution", text)
            self.assertIn("house.pgm", text)


if __name__ == "__main__":
    unittest.main()
