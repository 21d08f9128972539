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

from youbot_client import scenario as sc  # noqa: E402


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    sc.add_explore_args(ap, time_budget=420.0)  # generated houses vary in size
    return sc.run_seeds(ap, "explore_seeds", sc.score_explore)


if __name__ == "__main__":
    sys.exit(main())
