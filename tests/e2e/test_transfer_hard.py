"""End-to-end TransferObjects from the HARD table without GPS, on the real youbot-server at
--speed 0: the scenario script clients/python/scenarios/transfer_seeds.py, run as a remote
user runs it, resets the server to a generated house in NONE (SLAM), runs one full-chain
TransferObjects from the HARD table and scores it through GetGroundTruth. The bar is the
issue's: at least 80 % of the hard table's objects on the target table (in any posture),
none on the floor, the mission SUCCEEDED, and its result (moved and standing) equal to the
truth.

The seed run here is 4 (a packed table with lying objects; 5 of 5 moved in the server runs
of the README). Set YOUBOT_E2E_HARD_SEEDS (e.g. "1-10") to score more houses; the rates of
seeds 1-10 are in server/autonomy/manipulation/README.md.
"""

from __future__ import annotations

import os
import unittest

from harness import Server
from test_scenarios import run_script

SEEDS = os.environ.get("YOUBOT_E2E_HARD_SEEDS", "4")


class HardTransferE2E(unittest.TestCase):
    def test_hard_table_without_gps_moves_80_percent_and_drops_none(self):
        server = Server(speed=0).start()
        self.addCleanup(server.stop)
        code, out, report = run_script("transfer_seeds.py", server.target, "--seeds", SEEDS, "--mode", "NONE",
                                       "--source", "HARD", "--min-moved", "0.8", "--min-standing", "0",
                                       timeout=3000.0)
        self.assertIsNotNone(report, out)
        for run in report["runs"]:
            m = run["metrics"]
            print(f"hard transfer e2e, {run['name']}: {m['objects_moved_true']}/{m['objects_on_source']} on the "
                  f"target ({m['objects_standing_true']} standing), {m['objects_on_floor']} on the floor, reported "
                  f"{m['objects_moved_reported']} ({m['objects_standing_reported']} standing), "
                  f"{m['mission_sim_s']:.0f} s of sim time, {m['wall_time_s']:.0f} s wall, not moved: {m['reasons']}")
        failed = [f"{r['name']}: {c['name']} = {c.get('value')}" for r in report["runs"] for c in r["checks"]
                  if not c["passed"]]
        self.assertEqual(failed, [], out)
        self.assertEqual(code, 0, out)
        self.assertTrue(report["passed"])


if __name__ == "__main__":
    unittest.main()
