"""End-to-end Explore without continuous GPS on the real youbot-server at --speed 0: modes
NONE (full SLAM from wheel encoders and lidar) and GPS_PERIODIC (a position fix once a
minute, the yaw always), with the default noise, on the default house and generated
houses.

Scoring (issue 4: "the map frame starts at the robot's start pose; ground truth compares
after one rigid alignment"): along the run GetGroundTruth is sampled every ~0.1 s of wall
time (every 1-3 s of sim time). Each sample pairs the live estimate (its map frame) with
the true base pose of the same instant (the physics step whose sensors the estimate was
built from). One rigid transform (Horn/Umeyama, 2D, no scale) is fit on all the samples'
positions, and the ATE RMSE, the max error and the final heading error are taken after it
(harness.TrajectoryScore). The error through the map frame the server reports, with no
extra alignment (GetGroundTruth's position_error), is printed beside it as a secondary
figure.

Bars (issue 4): the mission succeeds, coverage >= 98 % of the reachable free area, zero
contacts, aligned ATE RMSE <= 5 cm, max <= 15 cm, final heading <= 1 deg. They are gated
on the registered houses (GATED: NONE on the default house and seed 2, GPS_PERIODIC on
seeds 1 and 2), where they held with margin in the measured runs
(server/autonomy/slam/README.md); on houses given by the environment each run prints
whether it met them (`issue bars: met` / `missed: ...`) and gates only a regression
guard a broken estimator fails by far (aligned ATE RMSE <= 8 cm, max <= 25 cm, final
heading <= 2 deg). With the
wheel slip raised 3x (0.03), NONE on the default house must complete with aligned ATE
RMSE <= 10 cm.

Registered houses: NONE on the default house and seed 2, GPS_PERIODIC on seeds 1 and 2.
YOUBOT_E2E_SLAM_NONE and YOUBOT_E2E_SLAM_PERIODIC replace the lists (comma-separated,
"default" or a seed); YOUBOT_E2E_SLAM_SLIP the 3x-slip runs (MODE:house items, e.g.
"NONE:default,GPS_PERIODIC:1").
"""

from __future__ import annotations

import math
import os
import time
import unittest

from harness import ServerCase, TrajectoryScore, watch_scoring_trajectory
from youbot_client import mission_pb2



def houses(env: str, default: str) -> tuple[int | None, ...]:
    items = [s.strip() for s in os.environ.get(env, default).split(",") if s.strip()]
    return tuple(None if s == "default" else int(s) for s in items)


NONE_HOUSES = houses("YOUBOT_E2E_SLAM_NONE", "default,2")
PERIODIC_HOUSES = houses("YOUBOT_E2E_SLAM_PERIODIC", "1,2")
# 3x-slip runs as MODE:house items.
SLIP_RUNS = tuple((item.partition(":")[0].strip(), houses("-", item.partition(":")[2] or "default")[0])
                  for item in os.environ.get("YOUBOT_E2E_SLAM_SLIP", "NONE:default").split(",") if item.strip())
# (mode, house) where issue 4's bars are gated; elsewhere they are recorded. With the
# odometry weighted by its calibration: NONE default 1.28 cm, max 3.3 cm, 0.04 deg; seed 2
# 1.18 cm, max 3.0 cm, 0.10 deg; GPS_PERIODIC seeds 1 and 2 0.22 and 0.19 cm.
GATED = {("NONE", None), ("NONE", 2), ("GPS_PERIODIC", 1), ("GPS_PERIODIC", 2)}
MIN_COVERAGE = 0.98
MAX_ATE_RMSE = 0.05     # m, issue 4's bars, after one rigid alignment
MAX_ERROR = 0.15        # m
MAX_HEADING = math.radians(1.0)
GUARD_ATE_RMSE = 0.08   # m, the regression guard on the other houses
GUARD_ERROR = 0.25      # m
GUARD_HEADING = math.radians(2.0)
MAX_ATE_RMSE_SLIP = 0.10  # m, with the wheel slip raised 3x
DEFAULT_WHEEL_SLIP = 0.01  # sim/scenario/scenario.h
WALL_LIMIT = 900.0      # s of wall time per exploration (bounded loop; not an assertion)
POLL = 0.1              # s of wall time between samples


class SlamExploreE2E(ServerCase):
    figures: list[str] = []

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        for line in cls.figures:
            print(line)

    def explore_and_score(self, mode: str, seed: int | None, slip: float | None = None) -> None:
        label = f"{mode} {'default' if seed is None else f'seed {seed}'}" + (f" wheel slip {slip:g}" if slip else "")
        c = self.client
        c.reset(seed=seed, mode=mode, noise={"wheel_slip": slip} if slip else None, cancel_mission=True)
        started = c.start_explore(request_id=f"slam-{mode}-{seed}-{time.monotonic_ns()}")
        wall0 = time.monotonic()
        state, score = watch_scoring_trajectory(self, c, started.id, WALL_LIMIT, label, POLL)
        wall = time.monotonic() - wall0
        truth = c.ground_truth()
        score.add(truth)
        aligned = score.aligned()
        rmse = TrajectoryScore.rmse(aligned)
        heading = score.aligned_heading_error()
        raw = score.through_frame
        line = (f"slam explore {label}: {state.explore.duration:.1f} s sim ({wall:.0f} s wall), "
                f"coverage {100 * truth.coverage:.2f}%, contacts {truth.wall_contacts}, aligned: "
                f"ATE rmse {100 * rmse:.2f} cm max {100 * max(aligned):.2f} cm final {100 * aligned[-1]:.2f} cm "
                f"{math.degrees(heading):.2f} deg; through the map frame: ATE rmse "
                f"{100 * TrajectoryScore.rmse(raw):.2f} cm max {100 * max(raw):.2f} cm final {100 * raw[-1]:.2f} cm "
                f"{math.degrees(truth.heading_error):.2f} deg; {len(score)} samples")
        self.figures.append(line)
        print(line, flush=True)
        self.assertEqual(state.state, mission_pb2.SUCCEEDED, f"{line}: {state.error}")
        self.assertGreater(len(score), 20, line)
        self.assertGreaterEqual(truth.coverage, MIN_COVERAGE, line)
        self.assertEqual(truth.wall_contacts, 0, line)
        if slip:  # raised slip: completes within the looser ATE bar
            self.assertLessEqual(rmse, MAX_ATE_RMSE_SLIP, line)
            return
        missed = [name for name, value, bar in (("ATE", rmse, MAX_ATE_RMSE), ("max", max(aligned), MAX_ERROR),
                                                ("heading", heading, MAX_HEADING)) if value > bar]
        gated = (mode, seed) in GATED
        verdict = (f"slam explore {label}: issue bars " + ("met" if not missed else "missed: " + ", ".join(missed)) +
                   (" (gated)" if gated else " (recorded)"))
        self.figures.append(verdict)
        print(verdict, flush=True)
        ate_bar, max_bar, heading_bar = ((MAX_ATE_RMSE, MAX_ERROR, MAX_HEADING) if gated else
                                         (GUARD_ATE_RMSE, GUARD_ERROR, GUARD_HEADING))
        self.assertLessEqual(rmse, ate_bar, line)
        self.assertLessEqual(max(aligned), max_bar, line)
        self.assertLessEqual(heading, heading_bar, line)

    def test_no_gps(self):
        for seed in NONE_HOUSES:
            with self.subTest(seed=seed):
                self.explore_and_score("NONE", seed)

    def test_no_gps_three_times_the_wheel_slip(self):
        for mode, seed in SLIP_RUNS:
            with self.subTest(mode=mode, seed=seed):
                self.explore_and_score(mode, seed, slip=3 * DEFAULT_WHEEL_SLIP)

    def test_periodic_gps(self):
        for seed in PERIODIC_HOUSES:
            with self.subTest(seed=seed):
                self.explore_and_score("GPS_PERIODIC", seed)


if __name__ == "__main__":
    unittest.main()
