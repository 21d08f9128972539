#!/usr/bin/python3
"""The demo mission of `make run`: a short scripted drive, scored through ground truth.

    /usr/bin/python3 clients/python/scenarios/demo_drive.py --target 127.0.0.1:50051 [--token T]
        [--seed N | --no-reset] [--report FILE]

It resets the server to its default house (or the generated house of --seed; --no-reset
keeps the current world), runs the server's ScriptedDrive mission (forward, sideways,
turn, stop) with a progress bar (a server without that RPC gets the same drive sent from
here with SetBaseVelocity), then checks through GetGroundTruth that the robot moved and
turned and touched no wall. Prints a pass/fail table; --report writes JSON. Exit code 0
only if every check passed (1 a check failed, 2 the scenario could not run, 130 Ctrl-C).
"""

from __future__ import annotations

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import grpc  # noqa: E402

from youbot_client import YoubotError, mission_pb2  # noqa: E402
from youbot_client import scenario as sc  # noqa: E402

# (forward m/s, lateral m/s, yaw rate rad/s, seconds): the fallback drive.
SEGMENTS = [(0.25, 0.0, 0.0, 2.0), (0.0, 0.2, 0.0, 1.5), (0.0, 0.0, 0.8, 2.0), (0.0, 0.0, 0.0, 0.5)]


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--seed", type=int, default=None, help="reset to the generated house of this seed")
    src.add_argument("--no-reset", action="store_true", help="drive in the current world")
    ap.add_argument("--min-distance", type=float, default=0.1, metavar="M", help="the robot must move this far")
    args = ap.parse_args()
    report = sc.Report("demo_drive", args.target)
    run = report.run("default house" if args.seed is None and not args.no_reset
                     else f"seed {args.seed}" if args.seed is not None else "current world")

    def body():
        with sc.connect(args) as yb:
            if not args.no_reset:
                status = yb.reset(seed=args.seed, cancel_mission=True)
                report.info["scenario_name"] = status.scenario_name
            t0 = yb.ground_truth()
            report.info["method"] = "ScriptedDrive mission"
            try:
                m = yb.scripted_drive(progress=sc.progress(args), timeout=min(args.timeout, 300.0))
                run.mission(m)
                run.check("mission succeeded", m.state == mission_pb2.SUCCEEDED, sc.state_name(m), "SUCCEEDED")
            except YoubotError as e:
                if e.code != grpc.StatusCode.UNIMPLEMENTED:
                    raise
                report.info["method"] = "SetBaseVelocity segments"
                for fwd, lat, yaw, dur in SEGMENTS:
                    yb.drive(fwd, lat, yaw, dur)
            time.sleep(0.5)
            t1 = yb.ground_truth()
        p0, p1 = t0.robot_pose, t1.robot_pose
        moved = math.hypot(p1.x - p0.x, p1.y - p0.y)
        turned = abs(math.atan2(math.sin(p1.yaw - p0.yaw), math.cos(p1.yaw - p0.yaw)))
        contacts = t1.wall_contacts - t0.wall_contacts if t1.wall_contacts >= t0.wall_contacts else t1.wall_contacts
        run.at_least("robot moved", moved, args.min_distance, "{:.2f}", " m")
        run.at_least("robot turned", math.degrees(turned), 5.0, "{:.0f}", " deg")
        run.at_most("wall contacts", float(contacts), 0.0, "{:.0f}")
        run.metrics.update({"moved_m": moved, "turned_rad": turned, "wall_contacts": int(contacts),
                            "sim_time_s": t1.sim_time - t0.sim_time})

    return sc.run_scenario(report, args, body)

if __name__ == "__main__":
    sys.exit(main())
