#!/usr/bin/python3
"""Load test: an exploration of the default house under load, on loopback.

    /usr/bin/python3 tests/load/test_load.py --server build/server/app/youbot-server --load build/tests/load/youbot-load

It starts the real youbot-server at --speed 0 on ephemeral ports, starts Explore through
the Python client and, while the robot explores, runs youbot-load: 200 concurrent GetState
callers, 20 StreamMap subscribers and 50 dashboard WebSocket viewers for --duration wall
seconds. It checks that every caller, subscriber and viewer was served, that no error
other than RESOURCE_EXHAUSTED came back, that the server stayed healthy, and that the
exploration still succeeds. Every wait is bounded; exit code 0 only if all passed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "e2e"))

from harness import Server  # noqa: E402
from youbot_client import Client, mission_pb2  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", help="youbot-server binary")
    ap.add_argument("--load", required=True, help="youbot-load binary")
    ap.add_argument("--duration", type=float, default=20.0, help="wall seconds of load (default %(default)s)")
    ap.add_argument("--callers", type=int, default=200)
    ap.add_argument("--subscribers", type=int, default=20)
    ap.add_argument("--viewers", type=int, default=50)
    ap.add_argument("--mission-timeout", type=float, default=600.0, help="wall seconds for the exploration")
    args = ap.parse_args()
    if args.server:
        os.environ["YOUBOT_SERVER"] = os.path.abspath(args.server)

    checks: list[tuple[str, bool, str]] = []
    with Server(speed=0) as server, Client(server.target, timeout=30) as yb:
        mission = yb.start_explore(max_duration=600)
        load = subprocess.run([args.load, "--target", server.target, "--http-port", str(server.http_port),
                               "--callers", str(args.callers), "--subscribers", str(args.subscribers),
                               "--viewers", str(args.viewers), "--duration", str(args.duration)],
                              capture_output=True, text=True, timeout=args.duration + 120, stdin=subprocess.DEVNULL)
        sys.stderr.write(load.stderr)
        figures = json.loads(load.stdout.strip().splitlines()[-1]) if load.stdout.strip() else {}
        print("load:", json.dumps(figures))
        during = yb.get_mission(mission.id)
        checks.append(("load generator: all served, no unexpected errors", load.returncode == 0,
                       f"exit {load.returncode}, errors {figures.get('errors')}, ws errors {len(figures.get('ws_errors', []))}"))
        checks.append(("GetState answered", figures.get("getstate_ok", 0) > 0,
                       f"{figures.get('getstate_ok')} calls, p99 {figures.get('getstate_p99_ms', 0):.1f} ms"))
        checks.append(("StreamMap subscribers served", figures.get("map_streams_opened") == args.subscribers,
                       f"{figures.get('map_streams_opened')}/{args.subscribers}, "
                       f"{figures.get('map_rate_per_subscriber', 0):.2f} msg/s each"))
        checks.append(("dashboard viewers connected", figures.get("ws_connected") == args.viewers,
                       f"{figures.get('ws_connected')}/{args.viewers}, {figures.get('ws_frames')} frames"))
        checks.append(("only RESOURCE_EXHAUSTED errors",
                       set(figures.get("errors", {})) <= {"RESOURCE_EXHAUSTED"} and not figures.get("ws_errors"),
                       str(figures.get("errors", {}))))
        checks.append(("the mission ran during the load", during.state in (mission_pb2.RUNNING, mission_pb2.SUCCEEDED),
                       mission_pb2.MissionState.Name(during.state)))
        checks.append(("server healthy after the load", yb.health() == "SERVING", ""))
        final = yb.watch(mission.id, progress=False, timeout=args.mission_timeout)
        truth = yb.ground_truth()
        checks.append(("exploration succeeded", final.state == mission_pb2.SUCCEEDED,
                       mission_pb2.MissionState.Name(final.state) + (f": {final.error}" if final.error else "")
                       + f", coverage {truth.coverage * 100:.1f} %, {final.progress.elapsed:.0f} s sim"))
        checks.append(("no wall contact", truth.wall_contacts == 0, f"{truth.wall_contacts}"))
    code = server.proc.returncode if server.proc else None
    checks.append(("server exited cleanly", code == 0, f"exit {code}"))
    for name, ok, detail in checks:
        print(f"  {'PASS' if ok else 'FAIL'}  {name}  {detail}")
    failed = sum(1 for c in checks if not c[1])
    print(f"{len(checks) - failed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
