"""End-to-end fault tests against the real youbot-server binary:

- watchers that vanish mid-watch (killed processes, dropped channels) do not disturb the
  mission, which still succeeds;
- a driver that vanishes mid-drive: the dead-man timeout stops the base;
- the e-stop works from every state (idle, manual driving, each mission, paused, arm and
  gripper moving, already stopped): the mission is cancelled and the base stays put;
- SIGTERM mid-mission stops the robot and the server exits 0.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import threading
import unittest

import grpc

from harness import PYTHON, Server, ServerCase, cli_env, wait_until
from youbot_client import Client, YoubotError, mission_pb2

TERMINAL = (mission_pb2.SUCCEEDED, mission_pb2.FAILED, mission_pb2.CANCELED)


def planar(a, b) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


def cli_proc(target: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([PYTHON, "-m", "youbot_client", "--target", target, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, env=cli_env(), stdin=subprocess.DEVNULL, start_new_session=True)


class FaultsE2E(ServerCase):
    SERVER_ARGS = {"speed": 1}

    def setUp(self):
        super().setUp()
        self.client.set_speed(1)
        self.client.resume()

    def sim_wait(self, seconds: float):
        t0 = self.client.state().sim_time
        wait_until(lambda: self.client.state().sim_time >= t0 + seconds, 30 + 3 * seconds,
                   what=f"{seconds} s of sim time")

    def test_watchers_that_vanish_do_not_disturb_the_mission(self):
        m = self.client.start_scripted_drive()
        t0 = self.client.ground_truth().robot_pose
        procs = [cli_proc(self.server.target, "--json", "mission", "watch", m.id) for _ in range(3)]
        # Library watches whose channels are closed under them.
        dropped: list[Exception] = []

        def dropped_watch():
            c = Client(self.server.target)
            try:
                for _ in c._stream(c.missions.WatchMission, mission_pb2.WatchMissionRequest(id=m.id)):
                    c.channel.close()
            except (YoubotError, ValueError, grpc.RpcError) as e:
                dropped.append(e)

        threads = [threading.Thread(target=dropped_watch, daemon=True) for _ in range(3)]
        for t in threads:
            t.start()
        try:
            wait_until(lambda: self.client.get_mission(m.id).progress.elapsed > 1.0, 60, what="the drive under way")
            for p in procs:
                self.assertIsNone(p.poll(), "a watcher ended before the mission")
                os.killpg(p.pid, signal.SIGKILL)
            for p in procs:
                p.wait(10)
            for t in threads:
                t.join(10)
            self.assertIn(self.client.get_mission(m.id).state, (mission_pb2.RUNNING, mission_pb2.SUCCEEDED))
            final = self.client.wait_mission(m.id, timeout=120)
        finally:
            for p in procs:
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait(10)
        self.assertEqual(final.state, mission_pb2.SUCCEEDED, final.error)
        t1 = self.client.ground_truth()
        self.assertGreater(planar(t0, t1.robot_pose), 0.1, "the drive moved the robot")
        self.assertEqual(t1.wall_contacts, 0)
        self.assertEqual(self.client.health(), "SERVING")

    def test_a_driver_that_vanishes_is_stopped_by_the_dead_man(self):
        driver = cli_proc(self.server.target, "drive", "--forward", "0.3", "--duration", "60")
        try:
            wait_until(lambda: self.client.state().measured_velocity.forward > 0.1, 60, what="the base to move")
            os.killpg(driver.pid, signal.SIGKILL)  # no stop command is ever sent
            driver.wait(10)
            wait_until(lambda: abs(self.client.state().measured_velocity.forward) < 0.01, 10,
                       what="the dead man to stop the base")
        finally:
            if driver.poll() is None:
                os.killpg(driver.pid, signal.SIGKILL)
                driver.wait(10)
        p1 = self.client.ground_truth().robot_pose
        self.sim_wait(0.5)
        self.assertLess(planar(p1, self.client.ground_truth().robot_pose), 0.01)
        self.assertEqual(self.client.state().commanded_velocity.forward, 0.0)

    def assert_estop_holds(self, label: str, mission_id: str | None = None):
        ack = self.client.estop(f"e2e: {label}")
        self.assertGreaterEqual(ack.sim_time, 0, label)
        s = self.client.state()
        self.assertTrue(s.emergency_stopped, label)
        self.assertEqual(s.active_mission_id, "", label)
        if mission_id:
            m = wait_until(lambda: (lambda x: x if x.state in TERMINAL else None)(self.client.get_mission(mission_id)),
                           10, what=f"{label}: the mission to end")
            self.assertEqual(m.state, mission_pb2.CANCELED, f"{label}: {m.error}")
        if not self.client.status().paused:
            wait_until(lambda: math.hypot(self.client.state().measured_velocity.forward,
                                          self.client.state().measured_velocity.lateral) < 0.02, 10,
                       what=f"{label}: the base to stop")
            p0 = self.client.ground_truth().robot_pose
            self.sim_wait(0.5)
            self.assertLess(planar(p0, self.client.ground_truth().robot_pose), 0.01, label)
        # Motion and missions are refused while stopped.
        with self.assertRaises(YoubotError, msg=label) as cm:
            self.client.set_velocity(0.2, 0, 0)
        self.assertEqual(cm.exception.code, grpc.StatusCode.FAILED_PRECONDITION, label)
        with self.assertRaises(YoubotError, msg=label) as cm:
            self.client.start_scripted_drive()
        self.assertEqual(cm.exception.code, grpc.StatusCode.FAILED_PRECONDITION, label)
        self.client.release_estop()
        self.assertFalse(self.client.state().emergency_stopped, label)

    def test_estop_works_from_every_state(self):
        self.assert_estop_holds("idle")

        stop = threading.Event()

        def drive():
            while not stop.is_set():
                try:
                    self.client.set_velocity(0.3, 0, 0)
                except YoubotError:
                    pass
                stop.wait(0.1)

        t = threading.Thread(target=drive, daemon=True)
        t.start()
        try:
            wait_until(lambda: self.client.state().measured_velocity.forward > 0.1, 30, what="manual driving")
            ack = self.client.estop("e2e: manual driving")
            self.assertGreaterEqual(ack.sim_time, 0)
            wait_until(lambda: abs(self.client.state().measured_velocity.forward) < 0.02, 10,
                       what="manual driving: the base to stop")
            p0 = self.client.ground_truth().robot_pose
            self.sim_wait(0.5)  # the driver keeps sending and is refused
            self.assertLess(planar(p0, self.client.ground_truth().robot_pose), 0.01)
        finally:
            stop.set()
            t.join(5)
        self.client.release_estop()

        m = self.client.start_scripted_drive()
        wait_until(lambda: self.client.get_mission(m.id).state == mission_pb2.RUNNING, 30, what="the drive running")
        self.assert_estop_holds("scripted drive", m.id)

        m = self.client.start_explore()
        wait_until(lambda: self.client.get_mission(m.id).progress.elapsed > 0.5, 60, what="the exploration running")
        self.assert_estop_holds("explore", m.id)

        # Arm and gripper under way (the motions of a grasp).
        self.client.set_arm([0.8, 0.6, -0.9, 0.5, 0.3])
        self.client.gripper(open=False)
        self.assert_estop_holds("arm and gripper moving")

        self.client.pause()
        try:
            self.assert_estop_holds("paused")
        finally:
            self.client.resume()

        self.client.estop("e2e: first")
        self.assert_estop_holds("already stopped")

        # The e-stop survives a reset.
        self.client.estop("e2e: before reset")
        self.client.reset(cancel_mission=True)
        self.assertTrue(self.client.state().emergency_stopped)
        self.client.release_estop()


class SigtermE2E(unittest.TestCase):
    def test_sigterm_mid_mission_stops_the_robot_and_exits_cleanly(self):
        server = Server(speed=1).start()
        try:
            with Client(server.target) as c:
                m = c.start_explore()
                wait_until(lambda: c.get_mission(m.id).progress.elapsed > 1.0, 60, what="the exploration running")
                watch_ended = threading.Event()

                def watch():
                    try:
                        for _ in c._stream(c.missions.WatchMission, mission_pb2.WatchMissionRequest(id=m.id)):
                            pass
                    except YoubotError:
                        pass
                    watch_ended.set()

                threading.Thread(target=watch, daemon=True).start()
                server.proc.send_signal(signal.SIGTERM)
                code = server.proc.wait(30)
                self.assertTrue(watch_ended.wait(10), "open streams end when the server stops")
        finally:
            server.stop()
        out = server.output()
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("SIGTERM, stopping the robot", out)
        for bad in ("terminate called", "Segmentation", "Aborted", "AddressSanitizer"):
            self.assertNotIn(bad, out)


if __name__ == "__main__":
    unittest.main()
