"""End-to-end Explore (GPS_ALWAYS) on the real youbot-server at --speed 0, through the
Python client: reset, explore, watch to completion, export the map (PGM+YAML read back),
and score the map through GetGroundTruth (coverage of the reachable free area, wall and
table contacts). The default house and five generated houses (fixed seeds).

Also: a second mission while Explore runs is ABORTED, a repeated request_id returns the
same mission, and CancelMission stops the base at once.
"""

from __future__ import annotations

import os
import re
import tempfile
import time
import unittest

import grpc

from harness import Server, wait_until
from youbot_client import Client, YoubotError, mission_pb2

QUEUED, RUNNING, SUCCEEDED, CANCELED = (mission_pb2.QUEUED, mission_pb2.RUNNING, mission_pb2.SUCCEEDED,
                                        mission_pb2.CANCELED)

# The generated houses (as in tests/bench/explore_bench.cc).
SEEDS = (1, 2, 3, 4, 5)
MIN_COVERAGE = 0.99
DEFAULT_HOUSE_LIMIT = 180.0   # s of sim time on the default house
SEED_LIMIT = 420.0            # s of sim time, a bound for the generated houses
WATCH_TIMEOUT = 420.0         # s of wall time per exploration


def read_pgm(data: bytes) -> tuple[int, int, int, bytes]:
    """Parses a binary PGM (P5): returns (width, height, maxval, pixels)."""
    tokens: list[bytes] = []
    i = 0
    while len(tokens) < 4:
        while i < len(data) and data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while i < len(data) and data[i:i + 1] != b"\n":
                i += 1
            continue
        j = i
        while j < len(data) and not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j])
        i = j
    if tokens[0] != b"P5":
        raise ValueError(f"not a binary PGM: magic {tokens[0]!r}")
    width, height, maxval = (int(t) for t in tokens[1:4])
    return width, height, maxval, data[i + 1:]


def read_map_yaml(text: str) -> dict:
    """The fields of a ROS map_server YAML file (flat key: value, origin as a list)."""
    out: dict = {}
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        key, _, value = line.partition(":")
        value = value.strip()
        if value.startswith("["):
            out[key.strip()] = [float(v) for v in value.strip("[]").split(",")]
        else:
            try:
                out[key.strip()] = float(value) if re.fullmatch(r"-?[0-9.eE+-]+", value) else value
            except ValueError:
                out[key.strip()] = value
    return out


class ExploreE2E(unittest.TestCase):
    server: Server
    client: Client
    figures: list[str] = []

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=0).start()
        cls.client = Client(cls.server.target, timeout=30.0)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        for line in cls.figures:
            print(line)

    def explore_and_score(self, label: str, seed: int | None, sim_limit: float):
        c = self.client
        c.reset(seed=seed, mode="GPS_ALWAYS", cancel_mission=True)
        request_id = f"explore-{label}-{time.monotonic_ns()}"
        started = c.start_explore(request_id=request_id)
        self.assertEqual(started.kind, mission_pb2.EXPLORE)
        self.assertEqual(started.state, QUEUED)
        again = c.start_explore(request_id=request_id)
        self.assertEqual(again.id, started.id, "a repeated request_id returns the same mission")

        updates = []
        wall0 = time.monotonic()
        final = c.watch(started.id, progress=False, timeout=WATCH_TIMEOUT, on_update=updates.append)
        wall = time.monotonic() - wall0
        state = c.get_mission(started.id)
        self.assertEqual(final.state, state.state)
        self.assertEqual(final.state, SUCCEEDED, f"{label}: mission ended {final.state} ({final.error}), phase {final.phase}")

        # Progress: phases, growing distance and coverage, frontiers, elapsed sim time.
        phases = {u.phase for u in updates}
        self.assertIn("navigating", phases, f"{label}: phases {phases}")
        elapsed = [u.progress.elapsed for u in updates]
        self.assertEqual(elapsed, sorted(elapsed), "elapsed sim time never goes back")
        self.assertGreater(max(u.progress.frontier_count for u in updates), 0)
        self.assertGreater(final.progress.coverage, 10.0)
        self.assertGreater(final.progress.distance_travelled, 1.0)
        dist = [u.progress.distance_travelled for u in updates]
        self.assertEqual(dist, sorted(dist), "distance travelled never goes back")

        result = final.explore
        self.assertGreater(result.map_version, 0)
        self.assertGreater(result.explored_area, 10.0)
        self.assertAlmostEqual(result.path_length, final.progress.distance_travelled, delta=0.5)
        self.assertGreater(result.duration, 0.0)
        self.assertLess(result.duration, sim_limit, f"{label}: exploring took {result.duration:.1f} s of sim time")

        # The map exported as PGM+YAML loads back and matches GetMap.
        grid = c.get_map()
        with tempfile.TemporaryDirectory() as tmp:
            written = c.export_map(os.path.join(tmp, f"{label}.pgm"), format="pgm")
            self.assertEqual(sorted(os.path.basename(p) for p in written), [f"{label}.pgm", f"{label}.yaml"])
            with open(os.path.join(tmp, f"{label}.pgm"), "rb") as f:
                width, height, maxval, pixels = read_pgm(f.read())
            with open(os.path.join(tmp, f"{label}.yaml")) as f:
                meta = read_map_yaml(f.read())
        self.assertEqual((width, height), (grid.width, grid.height))
        self.assertEqual(maxval, 255)
        self.assertEqual(len(pixels), width * height)
        self.assertTrue(set(pixels) <= {0, 205, 254}, f"pixel values {sorted(set(pixels))}")
        free_px = pixels.count(254)
        self.assertGreater(free_px * grid.resolution ** 2, 0.8 * result.explored_area)
        self.assertGreater(pixels.count(0), 100, "walls appear in the image")
        self.assertEqual(meta["image"], f"{label}.pgm")
        self.assertAlmostEqual(meta["resolution"], grid.resolution, places=6)
        self.assertEqual(len(meta["origin"]), 3)
        self.assertEqual(meta["negate"], 0)
        self.assertAlmostEqual(meta["occupied_thresh"], 0.65)
        self.assertAlmostEqual(meta["free_thresh"], 0.196)

        # Scored through ground truth.
        truth = c.ground_truth()
        self.assertGreater(truth.reachable_free_area, 10.0)
        self.assertGreaterEqual(truth.map_version, result.map_version)
        line = (f"explore {label}: {result.duration:.1f} s sim ({wall:.0f} s wall), path {result.path_length:.1f} m, "
                f"coverage {100 * truth.coverage:.2f}% of {truth.reachable_free_area:.1f} m^2 "
                f"(free {100 * truth.free_coverage:.2f}%), contacts {truth.wall_contacts}")
        self.figures.append(line)
        print(line, flush=True)
        self.assertGreaterEqual(truth.coverage, MIN_COVERAGE, line)
        self.assertEqual(truth.wall_contacts, 0, line)
        self.assertEqual(truth.contact_steps, 0, line)

    def test_default_house(self):
        self.explore_and_score("default", None, DEFAULT_HOUSE_LIMIT)

    def test_generated_houses(self):
        for seed in SEEDS:
            with self.subTest(seed=seed):
                self.explore_and_score(f"seed{seed}", seed, SEED_LIMIT)

    def test_second_mission_aborted_and_cancel_stops_at_once(self):
        c = self.client
        c.reset(mode="GPS_ALWAYS", cancel_mission=True)
        m = c.start_explore()
        wait_until(lambda: c.get_mission(m.id).state == RUNNING and abs(c.state().commanded_velocity.forward) +
                   abs(c.state().commanded_velocity.lateral) > 0.05, 60.0, what="Explore driving")
        with self.assertRaises(YoubotError) as err:
            c.start_scripted_drive()
        self.assertEqual(err.exception.code, grpc.StatusCode.ABORTED)
        self.assertIn(m.id, str(err.exception))
        with self.assertRaises(YoubotError) as err:
            c.start_explore()
        self.assertEqual(err.exception.code, grpc.StatusCode.ABORTED)

        canceled = c.cancel_mission(m.id)
        self.assertEqual(canceled.state, CANCELED)
        s = c.state()
        self.assertEqual(s.active_mission_id, "")
        v = s.commanded_velocity
        self.assertEqual((v.forward, v.lateral, v.yaw_rate), (0.0, 0.0, 0.0), "cancel zeroes the command at once")
        self.assertEqual(c.wait_mission(m.id, timeout=5).state, CANCELED)
        # The base comes to rest (acceleration-limited) and stays there.
        time.sleep(0.5)
        t1 = c.ground_truth()
        time.sleep(0.5)
        t2 = c.ground_truth()
        self.assertGreater(t2.sim_time, t1.sim_time)
        self.assertLess(abs(t2.robot_pose.x - t1.robot_pose.x) + abs(t2.robot_pose.y - t1.robot_pose.y), 1e-3)


if __name__ == "__main__":
    unittest.main()
