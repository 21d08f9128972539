#!/usr/bin/python3
"""Explore the default house and score it through ground truth.

    /usr/bin/python3 clients/python/scenarios/explore_default_house.py --target HOST:PORT [--token T]
        [--mode NONE] [--min-coverage 0.99] [--time-budget 180] [--report FILE]

It resets the server to its default house (optionally in another localization mode),
runs Explore with a progress bar and checks through GetGroundTruth: the mission
succeeded, the map covers --min-coverage of the reachable free area, the robot touched no
wall or table, the exploration took at most --time-budget s of sim time, and the final
localization error is small. Prints a pass/fail table; --report writes JSON. Exit code 0
only if every check passed (1 a check failed, 2 the scenario could not run, 130 Ctrl-C).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from youbot_client import scenario as sc  # noqa: E402


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    sc.add_explore_args(ap)
    args = ap.parse_args()
    report = sc.Report("explore_default_house", args.target)
    run = report.run("default house" + (f" ({args.mode})" if args.mode else ""))

    def body():
        with sc.connect(args) as yb:
            status = yb.reset(mode=args.mode, cancel_mission=True)
            report.info["scenario_name"] = status.scenario_name
            sc.score_explore(yb, run, args)

    return sc.run_scenario(report, args, body)


if __name__ == "__main__":
    sys.exit(main())
