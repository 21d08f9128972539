"""End-to-end: the Python client's mission helpers, map stream and map export against the
real youbot-server at --speed 0. explore(), identify_tables() and transfer_objects()
start, watch and return the final Mission; Ctrl-C (a KeyboardInterrupt while watching,
or SIGINT to the `youbot` CLI) cancels the mission; stream_map() yields numpy grids;
export_map() writes PGM+YAML and PNG files whose sizes match the grid."""

from __future__ import annotations

import os
import re
import signal
import struct
import subprocess
import tempfile
import threading
import unittest

import grpc
import numpy as np

from harness import PYTHON, Server, ServerCase, cli_env, read_pgm, try_map, wait_until
from youbot_client import Client, MapData, MissionInterrupted, MissionSummary, YoubotError, mission_pb2

TERMINAL = (mission_pb2.SUCCEEDED, mission_pb2.FAILED, mission_pb2.CANCELED)


class ClientMissionsE2E(ServerCase):
    SERVER_ARGS = {"speed": 0}

    def test_explore_returns_the_final_mission_with_progress(self):
        updates: list = []
        m = self.client.explore(max_duration=8.0, progress=False, timeout=240, on_update=updates.append)
        self.assertEqual(m.kind, mission_pb2.EXPLORE)
        self.assertIn(m.state, TERMINAL)
        self.assertEqual(updates[-1].id, m.id)
        self.assertGreaterEqual(len(updates), 2, "the watch sends the first state and then changes")
        if m.state == mission_pb2.FAILED:
            # 8 s of sim time is too short for the whole house: the limit is named.
            self.assertIn("max_duration", m.error)
        else:
            self.assertEqual(m.state, mission_pb2.SUCCEEDED)
            self.assertGreater(m.explore.explored_area, 0)
        self.assertGreater(m.progress.coverage, 1.0, "the robot mapped some floor")
        self.assertGreaterEqual(m.progress.elapsed, 7.0)
        s = MissionSummary.from_proto(m)
        self.assertTrue(s.terminal)
        self.assertEqual(s.kind, "EXPLORE")
        self.assertEqual(s.id, m.id)
        self.assertAlmostEqual(s.coverage, m.progress.coverage)
        self.assertEqual(self.client.summary(m.id).state, s.state)
        # The robot state is a separate snapshot, republished at the next control tick.
        wait_until(lambda: self.client.state().active_mission_id == "", 10, what="no active mission in the state")

    def test_keyboard_interrupt_cancels_the_mission(self):
        seen: list = []

        def interrupt_once_moving(mission):
            seen.append(mission)
            if mission.state == mission_pb2.RUNNING and mission.progress.elapsed > 0.5:
                raise KeyboardInterrupt

        with self.assertRaises(MissionInterrupted) as ctx:
            self.client.explore(progress=False, timeout=120, on_update=interrupt_once_moving)
        last = ctx.exception.mission
        self.assertTrue(last.id)
        self.assertEqual(last.state, mission_pb2.CANCELED)
        self.assertEqual(self.client.get_mission(last.id).state, mission_pb2.CANCELED)
        self.assertEqual(self.client.state().active_mission_id, "")
        # The base is at rest after the cancel: once its velocity servos have braked
        # (well within 0.5 s of sim time), it does not move over the next second.
        sim_cancel = self.client.state().sim_time
        wait_until(lambda: self.client.state().sim_time > sim_cancel + 0.5, 30, what="0.5 s of sim time")
        t0 = self.client.ground_truth().robot_pose
        sim0 = self.client.state().sim_time
        wait_until(lambda: self.client.state().sim_time > sim0 + 1.0, 30, what="1 s of sim time")
        t1 = self.client.ground_truth().robot_pose
        self.assertLess(abs(t1.x - t0.x) + abs(t1.y - t0.y), 0.02)

    def test_identify_and_transfer_start_watch_or_name_what_is_missing(self):
        # Right after a reset nothing is mapped: identify without explore_first and a
        # transfer without identified tables either run to a terminal state or are refused
        # with a status code that says what is missing.
        for call in (lambda: self.client.identify_tables(progress=False, timeout=300),
                     lambda: self.client.transfer_objects("EASY", progress=False, timeout=300)):
            try:
                m = call()
            except YoubotError as e:
                self.assertIn(e.code, (grpc.StatusCode.FAILED_PRECONDITION, grpc.StatusCode.UNIMPLEMENTED), str(e))
                self.assertTrue(e.message)
                self.assertIn(e.method, ("IdentifyTables", "TransferObjects"))
            else:
                self.assertIn(m.state, TERMINAL)
                self.assertIn(m.kind, (mission_pb2.IDENTIFY_TABLES, mission_pb2.TRANSFER_OBJECTS))
        with self.assertRaises(ValueError):
            self.client.transfer_objects(source=7.5, progress=False)  # neither a kind nor a table id

    def test_stream_map_yields_numpy_grids(self):
        maps = list(self.client.stream_map(rate=10, timeout=60, count=3))
        self.assertEqual(len(maps), 3)
        for m in maps:
            self.assertIsInstance(m, MapData)
            self.assertIsInstance(m.grid, np.ndarray)
            self.assertEqual(m.grid.dtype, np.int8)
            self.assertEqual(m.grid.shape, (m.height, m.width))
            self.assertTrue(((m.grid >= -1) & (m.grid <= 100)).all())
            self.assertEqual(m.path.shape[1:], (2,))
            self.assertEqual(m.frontiers.shape[1:], (3,))
        self.assertTrue(all(b.version > a.version for a, b in zip(maps, maps[1:])), [m.version for m in maps])
        self.assertGreater(maps[-1].known_free_area(), 0.5)
        # The robot lies on the map.
        row, col = maps[-1].world_to_cell(*maps[-1].robot_pose[:2])
        self.assertTrue(0 <= row < maps[-1].height and 0 <= col < maps[-1].width)

    def test_export_pgm_yaml_and_png_match_the_grid(self):
        # A map with confidently free cells (<= 19, white in the PGM) and walls.
        wait_until(lambda: try_map(self.client) is not None and int(((self.client.get_map().grid >= 0) &
                                                           (self.client.get_map().grid <= 19)).sum()) > 100,
                   60, what="a map with free cells")
        self.client.pause()  # a frozen map, so the export and GetMap show the same grid
        try:
            m = self.client.get_map()
            with tempfile.TemporaryDirectory() as d:
                files = self.client.export_map(os.path.join(d, "house.pgm"))
                self.assertEqual([os.path.basename(f) for f in files], ["house.pgm", "house.yaml"])
                width, height, maxval, pixels = read_pgm(os.path.join(d, "house.pgm"))
                self.assertEqual((width, height, maxval), (m.width, m.height, 255))
                # ROS map_server trinary: free 254, occupied 0, unknown 205; image row 0 is the top (max y).
                expected = np.full(m.grid.shape, 205, dtype=np.uint8)
                expected[(m.grid >= 0) & (m.grid <= 19)] = 254
                expected[m.grid >= 65] = 0
                got = np.frombuffer(pixels, dtype=np.uint8).reshape(height, width)
                self.assertTrue(np.array_equal(got, expected[::-1]), "PGM pixels differ from the grid")
                self.assertGreater(int((got == 254).sum()), 0, "free cells are white")
                self.assertGreater(int((got == 0).sum()), 0, "walls are black")
                with open(os.path.join(d, "house.yaml"), encoding="utf-8") as f:
                    yaml = f.read()
                self.assertRegex(yaml, r"image:\s*house\.pgm")
                res = float(re.search(r"resolution:\s*([0-9.eE+-]+)", yaml).group(1))
                self.assertAlmostEqual(res, m.resolution, places=6)
                origin = [float(x) for x in re.search(r"origin:\s*\[([^\]]*)\]", yaml).group(1).split(",")]
                self.assertAlmostEqual(origin[0], m.origin[0], places=5)
                self.assertAlmostEqual(origin[1], m.origin[1], places=5)

                files = self.client.export_map(d, format="png", name="snap")
                self.assertEqual([os.path.basename(f) for f in files], ["snap.png"])
                with open(files[0], "rb") as f:
                    png = f.read()
                self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")
                self.assertEqual(png[12:16], b"IHDR")
                self.assertEqual(struct.unpack(">II", png[16:24]), (m.width, m.height))
        finally:
            self.client.resume()
        with self.assertRaises(ValueError):
            self.client.export_map("x.pgm", format="bmp")


class CliExploreE2E(unittest.TestCase):
    """`youbot explore` with a progress bar; SIGINT cancels the mission and exits 130."""

    server: Server

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=0).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_cli_explore_shows_progress_and_sigint_cancels(self):
        proc = subprocess.Popen([PYTHON, "-m", "youbot_client", "--target", self.server.target, "explore", "--progress"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=cli_env(), stdin=subprocess.DEVNULL)
        err = bytearray()
        got_bar = threading.Event()

        def read_err():
            assert proc.stderr
            while True:
                b = proc.stderr.read1(4096) if hasattr(proc.stderr, "read1") else proc.stderr.read(1)
                if not b:
                    return
                err.extend(b)
                if b"explore running" in err and re.search(rb"\d+%", bytes(err)):
                    got_bar.set()

        t = threading.Thread(target=read_err, daemon=True)
        t.start()
        try:
            self.assertTrue(got_bar.wait(120), "no progress bar on stderr:\n" + err.decode(errors="replace"))
            with Client(self.server.target) as c:
                mid = wait_until(lambda: c.state().active_mission_id, 30, what="a running mission")
                proc.send_signal(signal.SIGINT)
                proc.wait(60)
                t.join(10)
                self.assertEqual(proc.returncode, 130, err.decode(errors="replace"))
                self.assertIn(b"interrupted", bytes(err))
                self.assertEqual(c.get_mission(mid).state, mission_pb2.CANCELED)
                self.assertEqual(c.state().active_mission_id, "")
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait(10)


if __name__ == "__main__":
    unittest.main()
