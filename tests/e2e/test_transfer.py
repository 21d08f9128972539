"""End-to-end TransferObjects on the real youbot-server at --speed 0, through the Python
client: reset to the default house, one full-chain TransferObjects (explore, identify the
tables, transfer from the EASY table onto the EMPTY one), watched to the end, and scored
through GetGroundTruth: every object of the easy table stands on the target table (tilt <
10 deg), none lies on the floor, and the mission's result agrees.

Also: before any identification a plain transfer is FAILED_PRECONDITION naming
full_chain; bad fields are INVALID_ARGUMENT naming the field; a repeated request_id
returns the same mission; a second mission meanwhile is ABORTED; the chain's phases show
each stage; the identified tables reach ListTables and the map snapshots; and the
scenario script clients/python/scenarios/transfer_default_house.py agrees.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import tempfile
import time
import unittest

import grpc

from harness import CLIENT_DIR, PYTHON, Server
from youbot_client import Client, YoubotError, common_pb2, mission_pb2

MAX_TILT = math.radians(10.0)
WATCH_TIMEOUT = 1500.0   # s of wall time for the whole chain
SCRIPT = os.path.join(CLIENT_DIR, "scenarios", "transfer_default_house.py")


class TransferE2E(unittest.TestCase):
    server: Server
    client: Client
    figures: list[str] = []

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=0).start()
        cls.client = Client(cls.server.target, timeout=30.0)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        for line in cls.figures:
            print(line)

    def test_a_preconditions_and_validation(self):
        c = self.client
        c.reset(cancel_mission=True)
        with self.assertRaises(YoubotError) as e:
            c.start_transfer_objects("EASY")
        self.assertEqual(e.exception.code, grpc.StatusCode.FAILED_PRECONDITION)
        self.assertIn("full_chain", e.exception.message)
        for source, target, field in (("EMPTY", "EMPTY", "source_kind"), ("EASY", "HARD", "target_kind"),
                                      ("t" * 100, "EMPTY", "source_table_id")):
            for full_chain in (False, True):
                with self.assertRaises(YoubotError) as e:
                    c.start_transfer_objects(source, target, full_chain=full_chain)
                self.assertEqual(e.exception.code, grpc.StatusCode.INVALID_ARGUMENT, e.exception.message)
                self.assertIn(field, e.exception.message)
        self.assertEqual(c.list_missions(), [], "refused starts queue nothing")

    def test_b_full_chain_on_the_default_house(self):
        c = self.client
        c.reset(mode="GPS_ALWAYS", cancel_mission=True)
        truth0 = c.ground_truth()
        easy = [t.name for t in truth0.tables if t.kind == common_pb2.EASY]
        empty = [t.name for t in truth0.tables if t.kind == common_pb2.EMPTY]
        self.assertEqual((len(easy), len(empty)), (1, 1))
        on_easy = [o.name for o in truth0.objects if o.on_table == easy[0]]
        self.assertGreater(len(on_easy), 0)

        request_id = f"transfer-{time.monotonic_ns()}"
        started = c.start_transfer_objects("EASY", "EMPTY", full_chain=True, request_id=request_id)
        self.assertEqual(started.kind, mission_pb2.TRANSFER_OBJECTS)
        again = c.start_transfer_objects("EASY", "EMPTY", full_chain=True, request_id=request_id)
        self.assertEqual(again.id, started.id, "a repeated request_id returns the same mission")
        with self.assertRaises(YoubotError) as e:
            c.start_explore()
        self.assertEqual(e.exception.code, grpc.StatusCode.ABORTED)
        self.assertIn(started.id, e.exception.message)

        updates: list = []
        wall0 = time.monotonic()
        final = c.watch(started.id, progress=False, timeout=WATCH_TIMEOUT, on_update=updates.append)
        wall = time.monotonic() - wall0
        self.assertIn(final.state, (mission_pb2.SUCCEEDED, mission_pb2.FAILED, mission_pb2.CANCELED))
        phases = [u.phase for u in updates]
        self.assertTrue(any(p.startswith("exploring") for p in phases), f"phases {sorted(set(phases))}")
        self.assertTrue(any(p.startswith("identifying") for p in phases), f"phases {sorted(set(phases))}")
        elapsed = [u.progress.elapsed for u in updates]
        self.assertEqual(elapsed, sorted(elapsed), "elapsed sim time never goes back")
        fractions = [u.progress.fraction for u in updates if u.state == mission_pb2.RUNNING]
        self.assertTrue(all(0.0 <= f <= 1.0 for f in fractions))
        self.assertGreater(max(fractions), 0.3, "the chain's exploring and identifying stages fill the bar")

        # The chain identified the tables: the map snapshots and ListTables serve them.
        snap = next(iter(c.stream_map(rate=10, timeout=30, count=1)))
        kinds = sorted(common_pb2.TableKind.Name(t.kind) for t in snap.tables)
        self.assertEqual(kinds, ["EASY", "EMPTY", "HARD"], "map snapshots carry the identified tables")
        listed = sorted(common_pb2.TableKind.Name(t.kind) for t in c.list_tables())
        self.assertEqual(listed, ["EASY", "EMPTY", "HARD"], "ListTables serves the chain's identification")
        sim_s = final.finished_sim_time - final.created_sim_time
        self.figures.append(f"transfer e2e: {mission_pb2.MissionState.Name(final.state)} after {sim_s:.1f} s of "
                            f"sim time ({wall:.0f} s wall), phase '{final.phase}', error '{final.error}'")

        stage = [u.progress.elapsed for u in updates if u.state == mission_pb2.RUNNING and u.phase
                 and not u.phase.startswith(("exploring", "identifying", "queued"))]
        transfer_t0 = min(stage) if stage else 0.0
        r = final.transfer_objects
        truth = c.ground_truth()
        standing = [o.name for o in truth.objects if o.on_table == empty[0] and o.tilt < MAX_TILT]
        on_target = [o.name for o in truth.objects if o.on_table == empty[0]]
        on_floor = [o.name for o in truth.objects if o.on_floor]
        self.figures.append(f"transfer e2e: {len(standing)}/{len(on_easy)} standing on the target (truth), "
                            f"{r.moved} reported moved ({r.standing} standing), {r.failed} failed "
                            f"{[o.reason for o in r.objects if not o.moved]}, {len(on_floor)} on the floor, "
                            f"{sum(o.attempts for o in r.objects)} grasp attempts, "
                            f"{(sim_s - transfer_t0) / len(on_easy):.1f} s of sim time per object "
                            f"(transfer stage from {transfer_t0:.0f} s of the mission's {sim_s:.0f} s)")
        self.assertEqual(final.state, mission_pb2.SUCCEEDED, f"{final.error} (phase {final.phase})")
        self.assertEqual(on_floor, [], "none on the floor")
        self.assertEqual(r.moved, len(on_target), "the result agrees with ground truth")
        self.assertEqual(r.standing, len(standing), "the result agrees with ground truth on standing")
        self.assertEqual(len(r.objects), len(on_easy))
        # DESIGN.md: every object of the easy table ends on the target, standing.
        self.assertEqual((r.moved, r.standing, r.failed), (len(on_easy), len(on_easy), 0),
                         [f"{o.index}: {o.reason}" for o in r.objects if not o.moved])
        self.assertEqual(sorted(standing), sorted(on_easy), "every easy object stands on the target table")

    def test_c_scenario_script(self):
        with tempfile.TemporaryDirectory() as tmp:
            report_path = os.path.join(tmp, "report.json")
            env = dict(os.environ)
            env.pop("YOUBOT_TOKEN", None)
            proc = subprocess.run([PYTHON, SCRIPT, "--target", self.server.target, "--no-progress",
                                   "--timeout", str(WATCH_TIMEOUT), "--report", report_path],
                                  capture_output=True, text=True, timeout=WATCH_TIMEOUT + 120, env=env,
                                  stdin=subprocess.DEVNULL)
            self.assertTrue(os.path.exists(report_path), proc.stdout + proc.stderr)
            with open(report_path, encoding="utf-8") as f:
                report = json.load(f)
        self.assertIn("transfer_default_house against", proc.stdout)
        checks = {c["name"]: c for r in report["runs"] for c in r["checks"]}
        self.assertEqual(proc.returncode, 0, proc.stdout + proc.stderr)
        self.assertTrue(report["passed"])
        self.assertTrue(checks["mission succeeded"]["passed"])
        self.assertEqual(checks["objects on the floor"]["number"], 0.0)

    def test_d_youbotctl_takes_table_kinds_in_any_case(self):
        # `youbotctl transfer --source EASY` means the EASY kind, as in the Python CLI, not a
        # table called "EASY": so `--target-table EASY` is refused naming target_kind.
        ctl = find_youbotctl()
        if ctl is None:
            self.skipTest("youbotctl is not built (cmake --build <dir> --target youbotctl)")
        self.client.reset(cancel_mission=True)
        proc = subprocess.run([ctl, "--target", self.server.target, "transfer", "--source", "EASY",
                               "--target-table", "EASY"], capture_output=True, text=True, timeout=60,
                              stdin=subprocess.DEVNULL)
        self.assertNotEqual(proc.returncode, 0, proc.stdout)
        self.assertIn("INVALID_ARGUMENT", proc.stderr + proc.stdout)
        self.assertIn("target_kind", proc.stderr + proc.stdout)


def find_youbotctl() -> str | None:
    """$YOUBOTCTL, else a youbotctl beside the server's build folder."""
    env = os.environ.get("YOUBOTCTL")
    if env:
        return env if os.access(env, os.X_OK) else None
    server = os.environ.get("YOUBOT_SERVER")
    if server:
        build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(server))))
        path = os.path.join(build, "clients", "cpp", "youbotctl")
        if os.access(path, os.X_OK):
            return path
    return None


if __name__ == "__main__":
    unittest.main()
