#!/usr/bin/env python3
"""Client tests: the real youbot-server binary driven by youbotctl and by the Node example.

Each test class starts its own server (speed 0, ephemeral ports) and stops it at the end.
Only 127.0.0.1 is used, and every wait is bounded. Standard library only.

    client_tests.py [--server PATH] --youbotctl PATH [--node PATH --node-dir DIR] CLASS...
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

GRPC_RE = re.compile(r"gRPC listening on 127\.0\.0\.1:(\d+)")
POSE_RE = r"x=(-?\d+\.\d+) y=(-?\d+\.\d+) yaw=(-?\d+\.\d+)"
TERMINAL = ("SUCCEEDED", "FAILED", "CANCELED")

CONFIG: dict[str, str] = {}  # filled from the command line in main()


class Server:
    """One youbot-server process on ephemeral ports."""

    def __init__(self, token: str | None = None, start_timeout: float = 90.0,
                 extra_args: tuple[str, ...] = (), ctl_args: tuple[str, ...] = ()):
        self.token = token
        self.extra_args = tuple(extra_args)  # more server flags
        self.ctl_args = tuple(ctl_args)      # youbotctl flags the health check needs (TLS)
        self.start_timeout = start_timeout
        self.proc: subprocess.Popen | None = None
        self.port = 0
        self._lines: list[str] = []
        self._lock = threading.Lock()
        self._announced = threading.Event()

    @property
    def target(self) -> str:
        return f"127.0.0.1:{self.port}"

    def output(self) -> str:
        with self._lock:
            return "".join(self._lines[-200:])

    def _read(self) -> None:
        assert self.proc and self.proc.stdout
        for line in self.proc.stdout:
            with self._lock:
                self._lines.append(line)
                if len(self._lines) > 2000:
                    del self._lines[:1000]
            m = GRPC_RE.search(line)
            if m and not self.port:
                self.port = int(m.group(1))
                self._announced.set()
        self._announced.set()  # the server exited

    def start(self) -> "Server":
        args = [CONFIG["server"], "--speed", "0", "--grpc-port", "0", "--http-port", "0"]
        if self.token:
            args += ["--token", self.token]
        args += list(self.extra_args)
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, text=True, start_new_session=True)
        threading.Thread(target=self._read, daemon=True).start()
        if not self._announced.wait(self.start_timeout) or not self.port:
            out = self.output()
            self.stop()
            raise RuntimeError(f"youbot-server did not announce its gRPC port in "
                               f"{self.start_timeout:.0f} s:\n{out}")
        health = ctl(self.target, *self.ctl_args, "health", "--wait", "60", timeout=90)
        if health.returncode != 0:
            out = self.output()
            self.stop()
            raise RuntimeError(f"youbot-server is not SERVING: {health.stdout}{health.stderr}\n{out}")
        return self

    def stop(self) -> None:
        if not self.proc or self.proc.poll() is not None:
            return
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)


def ctl(target: str, *args: str, token: str | None = None,
        timeout: float = 60.0) -> subprocess.CompletedProcess:
    """Runs youbotctl against `target` and returns its exit code and output."""
    cmd = [CONFIG["youbotctl"], "--target", target]
    if token:
        cmd += ["--token", token]
    env = {k: v for k, v in os.environ.items() if k not in ("YOUBOT_TOKEN", "YOUBOT_TARGET")}
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, env=env)


def node(target: str, *args: str, token: str | None = None,
         timeout: float = 180.0) -> subprocess.CompletedProcess:
    """Runs the Node example from clients/node against `target`."""
    node_dir = CONFIG["node_dir"]
    cmd = [CONFIG["node"], os.path.join(node_dir, "youbot_example.js"), "--target", target]
    if token:
        cmd += ["--token", token]
    env = dict(os.environ, NODE_PATH=os.path.join(node_dir, "node_modules"))
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, env=env, cwd=node_dir)


def describe(result: subprocess.CompletedProcess) -> str:
    return (f"exit {result.returncode}\n--- stdout\n{result.stdout[-4000:]}"
            f"\n--- stderr\n{result.stderr[-4000:]}")


def parse_pose(text: str, label: str) -> tuple[float, float, float]:
    m = re.search(rf"^{label}\s+{POSE_RE}", text, re.MULTILINE)
    if not m:
        raise AssertionError(f"no '{label}' pose in:\n{text}")
    return float(m.group(1)), float(m.group(2)), float(m.group(3))


class ServerTest(unittest.TestCase):
    """A test class with one server for all its tests."""

    token: str | None = None
    server_args: tuple[str, ...] = ()
    ctl_args: tuple[str, ...] = ()
    server: Server

    @classmethod
    def setUpClass(cls) -> None:
        if not CONFIG["server"]:
            raise RuntimeError("--server is needed for this test class")
        cls.server = Server(token=cls.token, extra_args=cls.server_args, ctl_args=cls.ctl_args).start()

    @classmethod
    def tearDownClass(cls) -> None:
        cls.server.stop()

    def ctl(self, *args: str, ok: bool = True, timeout: float = 60.0,
            token: str | None = None) -> subprocess.CompletedProcess:
        result = ctl(self.server.target, *args, token=token or self.token, timeout=timeout)
        if ok:
            self.assertEqual(result.returncode, 0, f"youbotctl {' '.join(args)}: {describe(result)}")
        return result

    def assertRpcError(self, result: subprocess.CompletedProcess, code: str) -> None:
        self.assertEqual(result.returncode, 1, describe(result))
        self.assertRegex(result.stderr, rf"\b{code}: ", describe(result))


class YoubotctlTest(ServerTest):
    """youbotctl against a server without a token."""

    def test_state_prints_pose(self) -> None:
        out = self.ctl("state").stdout
        x, y, yaw = parse_pose(out, "pose")
        self.assertTrue(all(math.isfinite(v) for v in (x, y, yaw)))
        self.assertRegex(out, r"(?m)^sim_time\s+\d+\.\d+ s")
        self.assertRegex(out, r"(?m)^mode\s+(GPS_ALWAYS|GPS_PERIODIC|NONE)")
        self.assertRegex(out, r"(?m)^lidar\s+684 rays")

    def test_json_state_is_one_message(self) -> None:
        out = self.ctl("--json", "state").stdout.strip().splitlines()
        self.assertEqual(len(out), 1, out)
        state = json.loads(out[0])
        self.assertIn("sim_time", state)
        self.assertEqual(len(state["arm_joints"]), 5, state.get("arm_joints"))

    def test_status_and_health(self) -> None:
        out = self.ctl("status").stdout
        self.assertRegex(out, r"(?m)^speed\s+0\.00 \(as fast as possible\)")
        self.assertRegex(out, r"(?m)^scenario\s+\S+")
        self.assertEqual(self.ctl("health").stdout.strip(), "SERVING")

    def test_stream_state_counts_and_advances(self) -> None:
        out = self.ctl("stream-state", "--rate", "20", "--count", "5", timeout=30).stdout
        times = [float(m.group(1)) for m in re.finditer(r"(?m)^t=(\d+\.\d+) x=", out)]
        self.assertEqual(len(times), 5, out)
        self.assertGreater(times[-1], times[0], out)

    def test_drive_moves_ground_truth(self) -> None:
        # At real time a 1 s drive at 0.3 m/s moves about 0.3 m, clear of the walls.
        self.ctl("speed", "1")
        try:
            x0, y0, yaw0 = parse_pose(self.ctl("truth").stdout, "robot_pose")
            drive = self.ctl("drive", "--forward", "0.3", "--duration", "1.0", timeout=30)
            self.assertRegex(drive.stdout, r"drove \d+\.\d+ s \(\d+ commands\), stopped")
            commands = int(re.search(r"\((\d+) commands\)", drive.stdout).group(1))
            self.assertGreaterEqual(commands, 5, "resends must beat the 0.5 s dead man")
            time.sleep(0.5)
            x1, y1, _ = parse_pose(self.ctl("truth").stdout, "robot_pose")
        finally:
            self.ctl("speed", "0")
        forward = (x1 - x0) * math.cos(yaw0) + (y1 - y0) * math.sin(yaw0)
        sideways = -(x1 - x0) * math.sin(yaw0) + (y1 - y0) * math.cos(yaw0)
        self.assertGreater(forward, 0.1, f"moved ({x1 - x0:.3f}, {y1 - y0:.3f}) from yaw {yaw0:.3f}")
        self.assertLess(forward, 0.8)
        self.assertLess(abs(sideways), 0.1)
        # The last command was a stop: nothing is commanded any more.
        state = json.loads(self.ctl("--json", "state").stdout)
        for axis in ("forward", "lateral", "yaw_rate"):
            self.assertEqual(state.get("commanded_velocity", {}).get(axis, 0.0), 0.0, state)

    def test_arm_gripper_pan_are_acknowledged(self) -> None:
        self.assertRegex(self.ctl("arm", "0", "0.2", "-0.3", "0.1", "0").stdout, r"^ok sim_time=")
        self.assertRegex(self.ctl("gripper", "close").stdout, r"^ok sim_time=")
        self.assertRegex(self.ctl("pan", "0.5").stdout, r"^ok sim_time=")
        state = json.loads(self.ctl("--json", "state").stdout)
        self.assertAlmostEqual(state["arm_targets"][1], 0.2, places=6)
        self.assertTrue(state["gripper_closed"])
        self.ctl("gripper", "open")

    def test_out_of_range_is_invalid_argument(self) -> None:
        self.assertRpcError(self.ctl("drive", "--forward", "5", "--duration", "0.2", ok=False),
                            "INVALID_ARGUMENT")
        self.assertRpcError(self.ctl("mission", "get", "no-such-mission", ok=False), "NOT_FOUND")

    def test_estop_latches_and_release_clears(self) -> None:
        self.ctl("estop", "client test")
        out = self.ctl("state").stdout
        self.assertRegex(out, r"(?m)^estop\s+LATCHED: client test")
        self.ctl("release")
        self.assertRegex(self.ctl("state").stdout, r"(?m)^estop\s+no")

    def test_demo_drive_wait_succeeds_and_is_listed(self) -> None:
        run = self.ctl("demo-drive", "--wait", timeout=120)
        self.assertRegex(run.stdout, r"(?m)^started \S+ SCRIPTED_DRIVE")
        progress = re.findall(r"(?m)^\[[#.]{20}\]\s+\d+\.\d% (RUNNING|SUCCEEDED)", run.stdout)
        self.assertGreaterEqual(len(progress), 2, run.stdout)
        self.assertRegex(run.stdout, r"(?m)^state\s+SUCCEEDED")
        mission_id = re.search(r"(?m)^id\s+(\S+)", run.stdout).group(1)
        self.assertIn(mission_id, self.ctl("missions").stdout)
        self.assertRegex(self.ctl("mission", "get", mission_id).stdout, r"(?m)^state\s+SUCCEEDED")
        self.ctl("mission", "wait", mission_id, "--timeout", "5")

    def test_interrupt_cancels_the_mission(self) -> None:
        # At real time the demo drive takes 6.5 s: Ctrl-C lands while it runs.
        self.ctl("speed", "1")
        try:
            proc = subprocess.Popen([CONFIG["youbotctl"], "--target", self.server.target,
                                     "demo-drive", "--wait"],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                    stdin=subprocess.DEVNULL)
            lines: list[str] = []
            deadline = time.monotonic() + 30
            assert proc.stdout
            while time.monotonic() < deadline:
                line = proc.stdout.readline()
                if not line:
                    break
                lines.append(line)
                if "RUNNING" in line:
                    break
            self.assertTrue(any("RUNNING" in l for l in lines), "".join(lines))
            proc.send_signal(signal.SIGINT)
            try:
                rest, err = proc.communicate(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                raise
        finally:
            self.ctl("speed", "0")
        out = "".join(lines) + rest
        self.assertIn("canceling mission", err)
        self.assertRegex(out, r"(?m)^state\s+CANCELED", out + err)
        self.assertEqual(proc.returncode, 1, out + err)
        mission_id = re.search(r"(?m)^id\s+(\S+)", out).group(1)
        self.assertRegex(self.ctl("mission", "get", mission_id).stdout, r"(?m)^state\s+CANCELED")

    def test_map_get_and_export(self) -> None:
        self.ctl("demo-drive", "--wait", timeout=120)  # the map exists once scans came in
        out = self.ctl("map", "get").stdout
        m = re.search(r"(?m)^grid\s+(\d+) x (\d+) cells at (\d+\.\d+) m", out)
        self.assertIsNotNone(m, out)
        self.assertGreater(int(m.group(1)) * int(m.group(2)), 0)
        with tempfile.TemporaryDirectory() as tmp:
            pgm_dir = os.path.join(tmp, "pgm")
            self.ctl("map", "export", "--format", "pgm", "--out", pgm_dir, "--name", "house")
            with open(os.path.join(pgm_dir, "house.pgm"), "rb") as f:
                self.assertEqual(f.read(2), b"P5")
            with open(os.path.join(pgm_dir, "house.yaml")) as f:
                yaml = f.read()
            self.assertIn("resolution", yaml)
            self.assertIn("house.pgm", yaml)
            self.ctl("map", "export", "--format", "png", "--out", tmp)
            with open(os.path.join(tmp, "map.png"), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_reset_to_seed_and_mode(self) -> None:
        before = int(re.search(r"(?m)^reset_count\s+(\d+)", self.ctl("status").stdout).group(1))
        self.ctl("reset", "--seed", "3", "--mode", "none", timeout=120)
        out = self.ctl("status").stdout
        self.assertRegex(out, r"(?m)^mode\s+NONE")
        after = int(re.search(r"(?m)^reset_count\s+(\d+)", out).group(1))
        self.assertEqual(after, before + 1, out)
        self.ctl("reset", "--default", "--mode", "gps_always", timeout=120)
        self.assertRegex(self.ctl("status").stdout, r"(?m)^mode\s+GPS_ALWAYS")


class YoubotctlTokenTest(ServerTest):
    """youbotctl against a server started with --token."""

    token = "client-test-token"

    def test_no_token_is_unauthenticated(self) -> None:
        result = ctl(self.server.target, "drive", "--forward", "0.1", "--duration", "0.2")
        self.assertRpcError(result, "UNAUTHENTICATED")

    def test_wrong_token_is_unauthenticated(self) -> None:
        for args in (("gripper", "close"), ("speed", "2"), ("release",)):
            result = ctl(self.server.target, *args, token="not-the-token")
            self.assertRpcError(result, "UNAUTHENTICATED")

    def test_right_token_is_accepted(self) -> None:
        self.assertRegex(self.ctl("gripper", "close").stdout, r"^ok sim_time=")
        self.ctl("gripper", "open")

    def test_reads_and_estop_need_no_token(self) -> None:
        for args in (("state",), ("status",), ("health",), ("missions",)):
            result = ctl(self.server.target, *args)
            self.assertEqual(result.returncode, 0, describe(result))
        self.assertEqual(ctl(self.server.target, "estop", "no token").returncode, 0)
        self.assertRpcError(ctl(self.server.target, "release"), "UNAUTHENTICATED")
        self.ctl("release")
        self.assertRegex(self.ctl("state").stdout, r"(?m)^estop\s+no")

    def test_token_from_environment(self) -> None:
        env = {k: v for k, v in os.environ.items() if k != "YOUBOT_TARGET"}
        env["YOUBOT_TOKEN"] = self.token or ""
        result = subprocess.run([CONFIG["youbotctl"], "--target", self.server.target, "pan", "0"],
                                capture_output=True, text=True, timeout=30, env=env,
                                stdin=subprocess.DEVNULL)
        self.assertEqual(result.returncode, 0, describe(result))


TLS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "e2e", "tls")
TLS_CERT = os.path.join(TLS_DIR, "server.crt")


class YoubotctlTlsTest(ServerTest):
    """youbotctl against a server started with --tls-cert/--tls-key (the e2e test pair)."""

    server_args = ("--tls-cert", TLS_CERT, "--tls-key", os.path.join(TLS_DIR, "server.key"))
    ctl_args = ("--tls-ca", TLS_CERT)

    def test_tls_ca_connects(self) -> None:
        result = self.ctl("--tls-ca", TLS_CERT, "state")
        self.assertRegex(result.stdout, r"(?m)^sim_time\s")
        self.assertRegex(self.ctl("--tls-ca", TLS_CERT, "gripper", "close").stdout, r"^ok sim_time=")

    def test_plaintext_and_untrusting_clients_fail(self) -> None:
        self.assertRpcError(ctl(self.server.target, "--deadline", "3", "state"), "UNAVAILABLE")
        self.assertRpcError(ctl(self.server.target, "--tls", "--deadline", "3", "state"), "UNAVAILABLE")

    def test_a_tls_ca_that_is_not_pem_is_a_usage_error(self) -> None:
        result = ctl(self.server.target, "--tls-ca", os.path.abspath(__file__), "state")
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("--tls-ca", result.stderr)


class YoubotctlUsageTest(unittest.TestCase):
    """Usage errors exit 2 before any call; an unreachable server is UNAVAILABLE (exit 1)."""

    NOWHERE = "127.0.0.1:1"

    def test_bad_arguments_exit_2(self) -> None:
        cases = [
            (),
            ("bogus",),
            ("arm", "1", "2"),
            ("arm", "1", "2", "3", "4", "x"),
            ("drive", "--forward", "fast"),
            ("drive", "--forward", "nan"),
            ("drive", "--duration", "0"),
            ("drive", "--warp", "9"),
            ("gripper", "sideways"),
            ("pan",),
            ("reset", "--seed", "1", "--default"),
            ("reset", "--mode", "sometimes"),
            ("reset", "--seed", "-4"),
            ("mission",),
            ("mission", "get"),
            ("map", "export", "--format", "jpg"),
            ("stream-state", "--rate", "0"),
            ("state", "extra"),
            ("speed",),
            ("--target",),
        ]
        for args in cases:
            with self.subTest(args=args):
                result = subprocess.run([CONFIG["youbotctl"], *args], capture_output=True,
                                        text=True, timeout=30, stdin=subprocess.DEVNULL)
                self.assertEqual(result.returncode, 2, describe(result))
                self.assertIn("youbotctl: ", result.stderr)

    def test_help_exits_0(self) -> None:
        for args in (("--help",), ("drive", "--help"), ("map", "export", "-h")):
            result = subprocess.run([CONFIG["youbotctl"], *args], capture_output=True, text=True,
                                    timeout=30, stdin=subprocess.DEVNULL)
            self.assertEqual(result.returncode, 0, describe(result))
            self.assertIn("usage: youbotctl", result.stdout)

    def test_unreachable_server_is_unavailable(self) -> None:
        result = ctl(self.NOWHERE, "state", "--deadline", "5", timeout=30)
        self.assertEqual(result.returncode, 1, describe(result))
        self.assertRegex(result.stderr, r"\bUNAVAILABLE: ")


class NodeExampleTest(ServerTest):
    """The Node example (clients/node) against a server started with --token."""

    token = "node-test-token"

    @classmethod
    def setUpClass(cls) -> None:
        modules = os.path.join(CONFIG["node_dir"], "node_modules", "@grpc", "grpc-js")
        if not os.path.isdir(modules):
            raise RuntimeError(f"{modules} is missing: run 'make deps-npm' (npm ci in clients/node)")
        super().setUpClass()

    def node(self, *args: str, token: str | None = None) -> subprocess.CompletedProcess:
        return node(self.server.target, *args, "--timeout", "120",
                    token=self.token if token is None else token)

    def check_run(self, result: subprocess.CompletedProcess, kind: str) -> re.Match:
        out = result.stdout
        self.assertRegex(out, rf"(?m)^state sim_time=\d+\.\d+ pose {POSE_RE}", describe(result))
        self.assertRegex(out, rf"(?m)^started mission \S+ {kind} ", describe(result))
        progress = re.findall(rf"(?m)^mission \S+ {kind} (RUNNING|QUEUED|CANCELING|"
                              rf"SUCCEEDED|FAILED|CANCELED) .*progress=\d+\.\d%", out)
        self.assertGreaterEqual(len(progress), 1, describe(result))
        final = re.search(rf"(?m)^final mission (\S+) {kind} ({'|'.join(TERMINAL)})", out)
        self.assertIsNotNone(final, describe(result))
        return final

    def test_scripted_drive_prints_progress_and_succeeds(self) -> None:
        # At real time the 6.5 s drive outlasts the example's connect and watch start; at
        # speed 0 it could end before the watch opened (seen: QUEUED, then SUCCEEDED only).
        self.ctl("speed", "1")
        try:
            result = self.node("--mission", "scripted_drive")
        finally:
            self.ctl("speed", "0")
        final = self.check_run(result, "SCRIPTED_DRIVE")
        self.assertEqual(final.group(2), "SUCCEEDED", describe(result))
        self.assertEqual(result.returncode, 0, describe(result))
        running = re.findall(r"(?m)^mission \S+ SCRIPTED_DRIVE RUNNING phase=(\w+)", result.stdout)
        self.assertTrue({"forward", "sideways", "turn"} & set(running), result.stdout)
        mission = self.ctl("mission", "get", final.group(1)).stdout
        self.assertRegex(mission, r"(?m)^state\s+SUCCEEDED")

    def test_explore_runs_to_a_terminal_state(self) -> None:
        result = self.node("--mission", "explore", "--max-duration", "20")
        final = self.check_run(result, "EXPLORE")
        self.assertEqual(result.returncode, 0 if final.group(2) == "SUCCEEDED" else 1,
                         describe(result))
        self.assertRegex(self.ctl("mission", "get", final.group(1)).stdout,
                         rf"(?m)^state\s+{final.group(2)}")

    def test_wrong_token_is_unauthenticated(self) -> None:
        result = self.node("--mission", "scripted_drive", token="wrong")
        self.assertEqual(result.returncode, 1, describe(result))
        self.assertRegex(result.stderr, r"error: UNAUTHENTICATED: ", describe(result))

    def test_bad_arguments_exit_2(self) -> None:
        result = self.node("--mission", "dance")
        self.assertEqual(result.returncode, 2, describe(result))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--server", default="", help="the youbot-server binary (for the server tests)")
    parser.add_argument("--youbotctl", required=True, help="the youbotctl binary")
    parser.add_argument("--node", default="node", help="the node binary")
    parser.add_argument("--node-dir", default="", help="clients/node")
    parser.add_argument("tests", nargs="+", help="test classes or Class.method names")
    args = parser.parse_args()
    CONFIG.update(server=args.server, youbotctl=args.youbotctl, node=args.node,
                  node_dir=args.node_dir)
    suite = unittest.defaultTestLoader.loadTestsFromNames(args.tests, sys.modules[__name__])
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
