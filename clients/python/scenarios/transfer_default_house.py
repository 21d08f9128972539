#!/usr/bin/python3
"""Explore, identify the tables and transfer the easy table's objects on the default house.

    /usr/bin/python3 clients/python/scenarios/transfer_default_house.py --target HOST:PORT [--token T]
        [--mode NONE] [--source EASY|HARD|TABLE_ID] [--steps] [--min-moved 1.0] [--min-standing F]
        [--report FILE]

It resets the server to its default house (optionally in another localization mode) and
runs one full-chain TransferObjects (explore, identify the tables, then transfer), or with
--steps Explore, IdentifyTables and TransferObjects one by one, with a progress bar. It
scores the outcome through GetGroundTruth: the mission succeeded, --min-moved of the
source table's objects end on the empty table and --min-standing (default --min-moved)
stand there (tilt < --max-tilt deg), none lies on the floor, the source table is empty and
the mission's result (moved and standing) agrees with ground truth.
Prints a pass/fail table; --report writes JSON (metrics: sim time per object, first-try
grasps, mission time). Exit code 0 only if every check passed (1 a check failed, 2 the
scenario could not run, 130 Ctrl-C).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from youbot_client import scenario as sc  # noqa: E402


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    sc.add_transfer_args(ap)
    args = ap.parse_args()
    report = sc.Report("transfer_default_house", args.target)
    run = report.run(f"default house, from {args.source}" + (f" ({args.mode})" if args.mode else ""))

    def body():
        with sc.connect(args) as yb:
            status = yb.reset(mode=args.mode, cancel_mission=True)
            report.info["scenario_name"] = status.scenario_name
            sc.score_transfer(yb, run, args)

    return sc.run_scenario(report, args, body)


if __name__ == "__main__":
    sys.exit(main())
