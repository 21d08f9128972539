"""End-to-end IdentifyTables on the real youbot-server at --speed 0, through the Python
client: reset a house in a localization mode, start IdentifyTables with explore_first,
follow it to SUCCEEDED and score every table against GetGroundTruth: the nearest reported
table has its centre within 5 cm, its radius within 2 cm and the right kind (EMPTY, EASY,
HARD).

Scoring frame: the tables are reported in the autonomy's map frame. In GPS_ALWAYS that
frame is placed in the world with map_origin_in_world (the GPS defines it). In NONE and
GPS_PERIODIC they are scored as issue 4 defines the comparison: GetGroundTruth is sampled
along the whole mission (every ~0.1 s of wall time: the live estimate beside the true pose
of the same instant), ONE rigid transform is fit on those trajectory samples (Horn/Umeyama
2D, harness.TrajectoryScore; the tables play no part in the fit), and the table centres go
into the world through it. The centre error through the reported map frame, no extra
alignment, is printed beside it.

Registered: NONE on the default house and seeds 1..10 (issue 5's set; the mode whose
centres depend on the SLAM estimate), GPS_ALWAYS on the default house and seeds 2 and 4
(centre errors of 0.1 mm: the GPS places them). Measured: 6 to 14 s of wall time per
house on an idle 2-core machine. The tables bench (tests/bench, suite tables) runs the
default house and seeds 1..10 in both modes in process. YOUBOT_E2E_TABLES_HOUSES
replaces the list of test_registered_houses, e.g. "GPS_ALWAYS:default,NONE:4".
"""

from __future__ import annotations

import math
import os
import time
import unittest

from harness import Server, apply_rigid_2d, watch_scoring_trajectory
from youbot_client import Client, common_pb2, mission_pb2

SUCCEEDED = mission_pb2.SUCCEEDED

# (mode, seed or None for the default house).
HOUSES = (("GPS_ALWAYS", None), ("GPS_ALWAYS", 2), ("GPS_ALWAYS", 4)) + tuple(("NONE", s) for s in range(1, 11))
SLAM_HOUSE = ("NONE", None)
CENTRE_TOLERANCE = 0.05   # m
RADIUS_TOLERANCE = 0.02   # m
WATCH_TIMEOUT = 600.0     # s of wall time per house (explore and identify), a bound only
POLL = 0.1                # s of wall time between trajectory samples


def houses_from_env() -> tuple:
    text = os.environ.get("YOUBOT_E2E_TABLES_HOUSES", "").strip()
    if not text:
        return HOUSES
    out = []
    for item in text.split(","):
        mode, _, house = item.strip().partition(":")
        out.append((mode, None if house in ("", "default") else int(house)))
    return tuple(out)


def to_world(origin, x: float, y: float) -> tuple[float, float]:
    """A map-frame point in the world, with the map frame's pose in the world."""
    c, s = math.cos(origin.yaw), math.sin(origin.yaw)
    return origin.x + c * x - s * y, origin.y + s * x + c * y


class IdentifyTablesE2E(unittest.TestCase):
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

    def identify_and_score(self, mode: str, seed: int | None):
        label = f"{mode} {'default' if seed is None else f'seed {seed}'}"
        c = self.client
        c.reset(seed=seed, mode=mode, cancel_mission=True)
        wall0 = time.monotonic()
        started = c.start_identify_tables(explore_first=True, request_id=f"identify-{time.monotonic_ns()}")
        self.assertEqual(started.kind, mission_pb2.IDENTIFY_TABLES)
        final, score = watch_scoring_trajectory(self, c, started.id, WATCH_TIMEOUT, label, POLL)
        wall = time.monotonic() - wall0
        self.assertEqual(final.state, SUCCEEDED, f"{label}: mission ended {final.state} ({final.error}), "
                                                 f"phase {final.phase}")
        found = list(final.identify_tables.tables)
        listed = c.list_tables()
        self.assertEqual(len(listed), len(found), f"{label}: ListTables serves the mission's result")

        truth = c.ground_truth()
        score.add(truth)
        self.assertEqual(len(truth.tables), 3)
        origin = truth.map_origin_in_world
        frame = (origin.x, origin.y, origin.yaw)
        if mode != "GPS_ALWAYS":
            self.assertGreater(len(score), 20, f"{label}: trajectory samples")
            frame = score.alignment()
        lines, failures = [], []
        for t in truth.tables:
            best, best_d = None, math.inf
            for f in found:
                x, y = apply_rigid_2d(frame, f.x, f.y)
                d = math.hypot(x - t.x, y - t.y)
                if d < best_d:
                    best, best_d = f, d
            if best is None:
                failures.append(f"{t.name}: no table reported")
                continue
            rx, ry = to_world(origin, best.x, best.y)
            raw_d = math.hypot(rx - t.x, ry - t.y)
            kind, truth_kind = common_pb2.TableKind.Name(best.kind), common_pb2.TableKind.Name(t.kind)
            radius_error = abs(best.radius - t.radius)
            lines.append(f"{t.name} {truth_kind}: centre error {1e3 * best_d:.1f} mm "
                         f"({1e3 * raw_d:.1f} through the map frame), radius error "
                         f"{1e3 * radius_error:.1f} mm, read {kind} ({best.confidence:.2f})")
            if best_d >= CENTRE_TOLERANCE:
                failures.append(f"{t.name}: centre error {1e3 * best_d:.1f} mm")
            if radius_error >= RADIUS_TOLERANCE:
                failures.append(f"{t.name}: radius error {1e3 * radius_error:.1f} mm")
            if best.kind != t.kind:
                failures.append(f"{t.name}: {truth_kind} read as {kind}")
        line = (f"identify {label}: {final.progress.elapsed:.0f} s sim ({wall:.0f} s wall), {len(found)} tables, "
                f"final position error {1e3 * score.aligned()[-1]:.0f} mm aligned, "
                f"{1e3 * truth.position_error:.0f} mm through the map frame; " + "; ".join(lines))
        self.figures.append(line)
        print(line, flush=True)
        self.assertEqual(len(found), 3, line)
        return line, failures

    def slam_house(self):
        """The SLAM house's (line, failures), run once for the tests that share it."""
        cls = type(self)
        if not hasattr(cls, "_slam_result"):
            cls._slam_result = self.identify_and_score(*SLAM_HOUSE)
        return cls._slam_result

    def test_registered_houses(self):
        for mode, seed in houses_from_env():
            with self.subTest(mode=mode, seed=seed):
                line, failures = self.identify_and_score(mode, seed)
                self.assertEqual(failures, [], line)

    def test_none_found_and_classified(self):
        line, failures = self.slam_house()
        self.assertEqual([f for f in failures if "centre error" not in f], [], line)

    def test_none_centres_within_5cm(self):
        line, failures = self.slam_house()
        self.assertEqual(failures, [], line)


if __name__ == "__main__":
    unittest.main()
