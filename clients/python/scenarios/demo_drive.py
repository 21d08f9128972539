#!/usr/bin/python3
"""The demo mission of `make run`: a short scripted drive, scored through ground truth.

    /usr/bin/python3 clients/python/scenarios/demo_drive.py --target 127.0.0.1:50051 [--token T]

It runs the server's ScriptedDrive mission (forward, sideways, turn, stop) with a progress
bar; a server without that RPC gets the same drive sent from here with SetBaseVelocity.
It then checks through GetGroundTruth that the robot moved and touched no wall, prints a
pass/fail table and, with --report, writes a JSON report. Exit code 0 only if all passed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import grpc  # noqa: E402

from youbot_client import Client, MissionInterrupted, YoubotError, mission_pb2  # noqa: E402

# (forward m/s, lateral m/s, yaw rate rad/s, seconds): the fallback drive.
SEGMENTS = [(0.25, 0.0, 0.0, 2.0), (0.0, 0.2, 0.0, 1.5), (0.0, 0.0, 0.8, 2.0), (0.0, 0.0, 0.0, 0.5)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target", default=os.environ.get("YOUBOT_TARGET", "127.0.0.1:50051"))
    ap.add_argument("--token", default=os.environ.get("YOUBOT_TOKEN"))
    ap.add_argument("--report", help="write a JSON report to this file")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args()

    checks: list[tuple[str, bool, str]] = []
    with Client(args.target, token=args.token, timeout=20.0) as yb:
        try:
            yb.wait_ready(timeout=60)
            t0 = yb.ground_truth()
            how = "ScriptedDrive mission"
            try:
                m = yb.scripted_drive(progress=not args.no_progress, timeout=120)
                ok = m.state == mission_pb2.SUCCEEDED
                checks.append(("mission succeeded", ok, mission_pb2.MissionState.Name(m.state) + (f": {m.error}" if m.error else "")))
            except YoubotError as e:
                if e.code != grpc.StatusCode.UNIMPLEMENTED:
                    raise
                how = "SetBaseVelocity segments"
                for fwd, lat, yaw, dur in SEGMENTS:
                    yb.drive(fwd, lat, yaw, dur)
            time.sleep(0.5)
            t1 = yb.ground_truth()
        except MissionInterrupted as e:
            print(f"interrupted: mission {e.mission.id} cancelled", file=sys.stderr)
            return 130
        except YoubotError as e:
            print(f"error: {e.code.name}: {e.message}", file=sys.stderr)
            return 1
    p0, p1 = t0.robot_pose, t1.robot_pose
    moved = math.hypot(p1.x - p0.x, p1.y - p0.y)
    turned = abs(math.atan2(math.sin(p1.yaw - p0.yaw), math.cos(p1.yaw - p0.yaw)))
    contacts = t1.wall_contacts - t0.wall_contacts if t1.wall_contacts >= t0.wall_contacts else t1.wall_contacts
    checks.append(("robot moved", moved > 0.1, f"{moved:.2f} m"))
    checks.append(("robot turned", turned > 0.1, f"{math.degrees(turned):.0f} deg"))
    checks.append(("no wall contact", contacts == 0, f"{contacts} contacts"))

    print(f"\ndemo drive ({how})")
    width = max(len(c[0]) for c in checks)
    for name, ok, detail in checks:
        print(f"  {'PASS' if ok else 'FAIL'}  {name:<{width}}  {detail}")
    passed = sum(1 for c in checks if c[1])
    print(f"{passed} passed, {len(checks) - passed} failed")
    if args.report:
        with open(args.report, "w", encoding="utf-8") as f:
            json.dump({"scenario": "demo_drive", "method": how,
                       "checks": [{"name": n, "passed": ok, "detail": d} for n, ok, d in checks],
                       "passed": passed == len(checks)}, f, indent=2)
    return 0 if passed == len(checks) else 1


if __name__ == "__main__":
    sys.exit(main())
