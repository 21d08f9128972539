#!/usr/bin/python3
"""Explore generated houses (one per seed) and score each through ground truth.

    /usr/bin/python3 clients/python/scenarios/explore_seeds.py --target HOST:PORT [--token T]
        [--seeds 1,2,3 | --seeds 10-14] [--mode NONE] [--min-coverage 0.99] [--report FILE]

For every seed it resets the server to the generated house, runs Explore and checks
through GetGroundTruth: success, coverage of the reachable free area, no wall or table
contact, the sim-time budget (420 s by default) and the final localization error. The houses are new to the
autonomy, as on exam day. Prints one pass/fail table for all seeds; --report writes JSON.
Exit code 0 only if every check of every seed passed (1 a check failed, 2 the scenario
could not run, 130 Ctrl-C).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from youbot_client import YoubotError  # noqa: E402
from youbot_client import scenario as sc  # noqa: E402


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    sc.add_explore_args(ap, time_budget=420.0)  # generated houses vary in size
    ap.add_argument("--seeds", default="1,2,3", help="seeds: '1,2,3' or '10-14' (default %(default)s)")
    args = ap.parse_args()
    try:
        seeds = sc.parse_seeds(args.seeds)
    except ValueError as e:
        ap.error(str(e))
    report = sc.Report("explore_seeds", args.target)
    report.info["seeds"] = seeds

    def body():
        with sc.connect(args) as yb:
            for seed in seeds:
                run = report.run(f"seed {seed}" + (f" ({args.mode})" if args.mode else ""))
                try:
                    status = yb.reset(seed=seed, mode=args.mode, cancel_mission=True)
                    run.metrics["scenario_name"] = status.scenario_name
                    sc.score_explore(yb, run, args)
                except YoubotError as e:
                    run.fail(sc.error_text(e))  # record it and go on with the next seed

    return sc.run_scenario(report, args, body)


if __name__ == "__main__":
    sys.exit(main())
