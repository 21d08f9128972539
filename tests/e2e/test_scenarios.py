"""End-to-end: the scripted remote test clients of clients/python/scenarios/ against the real
server, run as a remote user runs them (a subprocess given --target). Each prints a
pass/fail table and writes a JSON report, and its exit code is 0 only if every check
passed: a passing run exits 0 with "passed": true, a run held to an impossible bar exits 1
and names the failing check, an unreachable server exits 2.

The exploration scripts run with the DESIGN.md bars by default. Set YOUBOT_E2E_SEEDS (e.g.
"1,2,3") to explore more generated houses than the one seed run here. The seed run here
is 7, the house the earlier explore stack failed on (in 2 of 4 runs it stopped at its
time limit with 90.2 % coverage); with the explore stack of the costmap's unknown band and
0.37 m lethal radius it passed twice in a row before it became the default here."""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import unittest

from harness import CLIENT_DIR, PYTHON, Server, cli_env

SCRIPTS = os.path.join(CLIENT_DIR, "scenarios")


def run_script(name: str, target: str, *args: str, timeout: float = 900.0):
    """Runs a scenario script; returns (exit code, stdout+stderr, report dict or None)."""
    with tempfile.TemporaryDirectory() as d:
        report = os.path.join(d, "report.json")
        p = subprocess.run([PYTHON, os.path.join(SCRIPTS, name), "--target", target, "--no-progress",
                            "--report", report, *args],
                           capture_output=True, text=True, timeout=timeout, env=cli_env(), stdin=subprocess.DEVNULL)
        data = None
        if os.path.exists(report):
            with open(report, encoding="utf-8") as f:
                data = json.load(f)
        return p.returncode, p.stdout + p.stderr, data


def checks(report: dict) -> dict[str, dict]:
    return {f"{r['name']}: {c['name']}": c for r in report["runs"] for c in r["checks"]}


class ScenarioScriptsE2E(unittest.TestCase):
    server: Server

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=0).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def assert_consistent(self, code: int, out: str, report: dict | None, scenario: str):
        self.assertIsNotNone(report, out)
        self.assertEqual(report["scenario"], scenario)
        self.assertEqual(report["target"], self.server.target)
        all_passed = all(c["passed"] for c in checks(report).values())
        self.assertEqual(report["passed"], all_passed and bool(report["runs"]), out)
        self.assertEqual(code == 0, report["passed"], out)
        self.assertIn("PASSED" if report["passed"] else "FAILED", out)
        for c in checks(report).values():
            self.assertIn(c["name"], out, "every check is in the table")

    def test_demo_drive_passes(self):
        code, out, report = run_script("demo_drive.py", self.server.target)
        self.assert_consistent(code, out, report, "demo_drive")
        self.assertEqual(code, 0, out)
        cs = checks(report)
        self.assertTrue(cs["default house: mission succeeded"]["passed"])
        self.assertGreater(cs["default house: robot moved"]["number"], 0.1)
        self.assertEqual(report["runs"][0]["missions"][0]["kind"], "SCRIPTED_DRIVE")

    def test_an_impossible_bar_fails_with_exit_1(self):
        code, out, report = run_script("demo_drive.py", self.server.target, "--min-distance", "1000")
        self.assert_consistent(code, out, report, "demo_drive")
        self.assertEqual(code, 1, out)
        moved = checks(report)["default house: robot moved"]
        self.assertFalse(moved["passed"])
        self.assertEqual(moved["limit"], ">= 1000.00 m")
        self.assertIn("FAIL", out)

    def test_an_unreachable_server_exits_2(self):
        code, out, report = run_script("explore_default_house.py", "127.0.0.1:1", "--wait", "1", timeout=60)
        self.assertEqual(code, 2, out)
        self.assertFalse(report["passed"])
        self.assertIn("UNAVAILABLE", report["runs"][0]["error"] + out)

    def test_transfer_seeds_against_an_unreachable_server_exits_2(self):
        code, out, report = run_script("transfer_seeds.py", "127.0.0.1:1", "--seeds", "2,4", "--wait", "1",
                                       timeout=60)
        self.assertEqual(code, 2, out)
        self.assertFalse(report["passed"])
        self.assertEqual(report["info"]["seeds"], [2, 4])
        self.assertIn("UNAVAILABLE", report["runs"][0]["error"] + out)

    def test_explore_default_house(self):
        code, out, report = run_script("explore_default_house.py", self.server.target)
        self.assert_consistent(code, out, report, "explore_default_house")
        run = report["runs"][0]
        m = run["metrics"]
        self.assertGreater(m["reachable_free_area_m2"], 30.0, "the default house has rooms")
        self.assertGreaterEqual(m["coverage"], 0.0)
        self.assertLessEqual(m["coverage"], 1.0)
        self.assertLessEqual(m["mapped_free_area_m2"], m["reachable_free_area_m2"] + 1e-6)
        self.assertEqual(run["missions"][0]["kind"], "EXPLORE")
        self.assertEqual(code, 0, "the default house must pass the DESIGN.md bars:\n" + out)

    def test_explore_seeds(self):
        seeds = os.environ.get("YOUBOT_E2E_SEEDS", "7")
        code, out, report = run_script("explore_seeds.py", self.server.target, "--seeds", seeds)
        self.assert_consistent(code, out, report, "explore_seeds")
        self.assertEqual(report["info"]["seeds"], [int(s) for s in seeds.split(",")])
        self.assertEqual(len(report["runs"]), len(report["info"]["seeds"]))
        for run in report["runs"]:
            self.assertGreater(run["metrics"]["reachable_free_area_m2"], 10.0, run["name"])
        self.assertEqual(code, 0, "every seed must pass the DESIGN.md bars:\n" + out)


if __name__ == "__main__":
    unittest.main()
