#!/usr/bin/python3
"""Explore, identify and transfer a table's objects on generated houses (one per seed).

    /usr/bin/python3 clients/python/scenarios/transfer_seeds.py --target HOST:PORT [--token T]
        [--seeds 1,2,3 | --seeds 1-10] [--mode NONE] [--source EASY|HARD] [--steps]
        [--min-moved 1.0] [--min-standing F] [--report FILE]

For every seed it resets the server to the generated house and runs the same chain and
scoring as transfer_default_house.py: one full-chain TransferObjects (or, with --steps,
Explore, IdentifyTables and TransferObjects one by one), then through GetGroundTruth the
mission's success, the shares of the source table's objects on the empty table and
standing there (tilt < --max-tilt deg), none on the floor, the source table empty and the result agreeing
with ground truth. The houses are new to the autonomy. Prints one pass/fail table for all
seeds; --report writes JSON. Exit code 0 only if every check of every seed passed (1 a
check failed, 2 the scenario could not run, 130 Ctrl-C).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from youbot_client import scenario as sc  # noqa: E402


def main() -> int:
    ap = sc.scenario_parser(__doc__)
    sc.add_transfer_args(ap)
    return sc.run_seeds(ap, "transfer_seeds", sc.score_transfer, lambda args: f", from {args.source}")


if __name__ == "__main__":
    sys.exit(main())
