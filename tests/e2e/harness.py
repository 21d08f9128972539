"""Runs the real youbot-server binary for end-to-end tests, as a remote user would.

The server starts on ephemeral ports (--grpc-port 0 --http-port 0) and announces them:
    gRPC listening on 127.0.0.1:PORT
    Dashboard: http://127.0.0.1:PORT/
Every wait here is bounded. Only 127.0.0.1 is used.
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import unittest
from typing import Any

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
CLIENT_DIR = os.path.join(REPO, "clients", "python")
PYTHON = "/usr/bin/python3"  # Debian's, with python3-grpcio

if CLIENT_DIR not in sys.path:
    sys.path.insert(0, CLIENT_DIR)

GRPC_RE = re.compile(r"gRPC listening on 127\.0\.0\.1:(\d+)")
HTTP_RE = re.compile(r"Dashboard: http://127\.0\.0\.1:(\d+)/")


def find_server() -> str:
    """The youbot-server binary: $YOUBOT_SERVER, else the first one under a build folder."""
    env = os.environ.get("YOUBOT_SERVER")
    if env:
        if not os.access(env, os.X_OK):
            raise FileNotFoundError(f"YOUBOT_SERVER={env} is not an executable")
        return env
    for build in sorted(d for d in os.listdir(REPO) if d.startswith("build")):
        for root, _dirs, files in os.walk(os.path.join(REPO, build)):
            if "youbot-server" in files:
                path = os.path.join(root, "youbot-server")
                if os.access(path, os.X_OK):
                    return path
    raise FileNotFoundError("youbot-server not found: build it or set YOUBOT_SERVER")


class Server:
    """One youbot-server process. Use as a context manager."""

    def __init__(self, binary: str | None = None, speed: float = 0.0, token: str | None = None,
                 extra_args: tuple[str, ...] = (), start_timeout: float = 90.0, tls_ca: str | None = None):
        self.binary = binary or find_server()
        self.speed = speed
        self.token = token
        self.extra_args = tuple(extra_args)
        self.start_timeout = start_timeout
        self.tls_ca = tls_ca  # the server serves TLS: health is checked over TLS with this CA
        self.proc: subprocess.Popen | None = None
        self.grpc_port = 0
        self.http_port = 0
        self.lines: list[str] = []
        self._lock = threading.Lock()
        self._ready = threading.Event()

    @property
    def target(self) -> str:
        return f"127.0.0.1:{self.grpc_port}"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.http_port}/"

    def output(self) -> str:
        with self._lock:
            return "".join(self.lines)

    def _reader(self) -> None:
        assert self.proc and self.proc.stdout
        for line in self.proc.stdout:
            with self._lock:
                self.lines.append(line)
                if len(self.lines) > 5000:
                    del self.lines[:1000]
            m = GRPC_RE.search(line)
            if m:
                self.grpc_port = int(m.group(1))
            m = HTTP_RE.search(line)
            if m:
                self.http_port = int(m.group(1))
            if self.grpc_port and self.http_port:
                self._ready.set()
        self._ready.set()

    def start(self) -> "Server":
        args = [self.binary, "--grpc-port", "0", "--http-port", "0", "--speed", f"{self.speed:g}"]
        if self.token:
            args += ["--token", self.token]
        args += list(self.extra_args)
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     stdin=subprocess.DEVNULL, cwd=REPO, start_new_session=True)
        threading.Thread(target=self._reader, daemon=True).start()
        if not self._ready.wait(self.start_timeout) or not (self.grpc_port and self.http_port):
            out = self.output()
            self.stop()
            raise RuntimeError(f"youbot-server did not announce its ports within {self.start_timeout:.0f} s:\n{out}")
        from youbot_client import Client

        with Client(self.target, tls_ca=self.tls_ca) as c:
            c.wait_ready(timeout=self.start_timeout)
        return self

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout: float = 15.0) -> int | None:
        """SIGINT, then SIGKILL after `timeout`. Returns the exit code."""
        if not self.proc:
            return None
        if self.proc.poll() is None:
            try:
                self.proc.send_signal(signal.SIGINT)
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        return self.proc.returncode

    def __enter__(self) -> "Server":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def run_cli(target: str, *args: str, token: str | None = None, timeout: float = 60.0,
            env_extra: dict | None = None) -> subprocess.CompletedProcess:
    """Runs `python3 -m youbot_client --target TARGET ARGS...` and returns the result."""
    env = dict(os.environ)
    env["PYTHONPATH"] = CLIENT_DIR + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("YOUBOT_TOKEN", None)
    if env_extra:
        env.update(env_extra)
    cmd = [PYTHON, "-m", "youbot_client", "--target", target]
    if token:
        cmd += ["--token", token]
    cmd += list(args)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, stdin=subprocess.DEVNULL)


def wait_until(pred, timeout: float, interval: float = 0.05, what: str = "condition"):
    """Polls pred() until it returns a truthy value; raises AssertionError after timeout."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        last = pred()
        if last:
            return last
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout:.1f} s waiting for {what} (last: {last!r})")


def cli_env(**extra: str) -> dict:
    """The environment for a client subprocess: clients/python importable, no inherited token."""
    env = dict(os.environ, PYTHONPATH=CLIENT_DIR, PYTHONDONTWRITEBYTECODE="1")
    env.pop("YOUBOT_TOKEN", None)
    env.update(extra)
    return env


class ServerCase(unittest.TestCase):
    """A test class sharing one server (SERVER_ARGS: Server keyword arguments) and one
    Client; every test starts on a fresh default house with no latched e-stop."""

    SERVER_ARGS: dict = {"speed": 0}
    server: Server
    client: Any  # youbot_client.Client

    @classmethod
    def setUpClass(cls):
        from youbot_client import Client

        cls.server = Server(**cls.SERVER_ARGS).start()
        cls.client = Client(cls.server.target, token=cls.SERVER_ARGS.get("token"), timeout=30.0)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        code = cls.server.stop()
        if code not in (0, None):
            print(f"note: youbot-server exited with {code}")

    def setUp(self):
        from youbot_client import YoubotError

        try:
            self.client.release_estop()
        except YoubotError:
            pass
        self.client.reset(cancel_mission=True)


def read_pgm(path: str) -> tuple[int, int, int, bytes]:
    """A binary PGM (P5) file: (width, height, maxval, pixels)."""
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5", fields[0]
    pos += 1  # the single whitespace after maxval
    width, height, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    return width, height, maxval, data[pos:pos + width * height]


def try_map(client):
    """GetMap as MapData, or None while the server has no map yet (FAILED_PRECONDITION)."""
    import grpc
    from youbot_client import YoubotError

    try:
        return client.get_map()
    except YoubotError as e:
        if e.code == grpc.StatusCode.FAILED_PRECONDITION:
            return None
        raise


def fit_rigid_2d(src: list[tuple[float, float]], dst: list[tuple[float, float]]) -> tuple[float, float, float]:
    """The rigid transform (x, y, yaw) that best maps the points `src` onto the index-aligned
    `dst` in the least-squares sense (Horn / Umeyama in 2D, no scale): centre both sets, the
    rotation from the cross-covariance, then the translation between the centroids.
    Identity for fewer than two pairs."""
    n = min(len(src), len(dst))
    if n < 2:
        return 0.0, 0.0, 0.0
    msx = sum(p[0] for p in src[:n]) / n
    msy = sum(p[1] for p in src[:n]) / n
    mdx = sum(p[0] for p in dst[:n]) / n
    mdy = sum(p[1] for p in dst[:n]) / n
    sxx = sxy = 0.0
    for (ax, ay), (bx, by) in zip(src[:n], dst[:n]):
        ax, ay, bx, by = ax - msx, ay - msy, bx - mdx, by - mdy
        sxx += ax * bx + ay * by
        sxy += ax * by - ay * bx
    yaw = math.atan2(sxy, sxx)
    c, s = math.cos(yaw), math.sin(yaw)
    return mdx - (c * msx - s * msy), mdy - (s * msx + c * msy), yaw


def apply_rigid_2d(transform: tuple[float, float, float], x: float, y: float) -> tuple[float, float]:
    """The point (x, y) through the transform (x, y, yaw)."""
    tx, ty, yaw = transform
    c, s = math.cos(yaw), math.sin(yaw)
    return tx + c * x - s * y, ty + s * x + c * y


def wrap_angle(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class TrajectoryScore:
    """Issue 4's comparison of the live pose estimate with the truth: GetGroundTruth samples
    along a run (the estimate in its map frame beside the true pose of the same instant),
    scored after ONE rigid alignment of the estimated positions onto the true ones, fit on
    all samples. `aligned` holds the per-sample errors after it; `through_frame` the
    server's own position_error (the estimate carried into the world through the map frame
    the server reports, no extra alignment), kept as a secondary figure."""

    def __init__(self) -> None:
        self.estimates: list[tuple[float, float, float]] = []  # map frame (x, y, yaw)
        self.truths: list[tuple[float, float, float]] = []     # world (x, y, yaw)
        self.through_frame: list[float] = []                   # m
        self.last_sim_time = -1.0

    def add(self, truth) -> bool:
        """Adds one GetGroundTruth answer; False (and nothing added) when its sim time is
        not newer than the last sample's."""
        if truth.sim_time <= self.last_sim_time:
            return False
        self.last_sim_time = truth.sim_time
        e, t = truth.estimated_pose, truth.robot_pose
        self.estimates.append((e.x, e.y, e.yaw))
        self.truths.append((t.x, t.y, t.yaw))
        self.through_frame.append(truth.position_error)
        return True

    def __len__(self) -> int:
        return len(self.estimates)

    def alignment(self) -> tuple[float, float, float]:
        """The map frame's pose in the world, fit on the trajectory samples."""
        return fit_rigid_2d([e[:2] for e in self.estimates], [t[:2] for t in self.truths])

    def aligned(self) -> list[float]:
        a = self.alignment()
        out = []
        for e, t in zip(self.estimates, self.truths):
            x, y = apply_rigid_2d(a, e[0], e[1])
            out.append(math.hypot(x - t[0], y - t[1]))
        return out

    def aligned_heading_error(self, index: int = -1) -> float:
        """|heading error| of sample `index` after the alignment, rad."""
        e, t = self.estimates[index], self.truths[index]
        return abs(wrap_angle(e[2] + self.alignment()[2] - t[2]))

    @staticmethod
    def rmse(errors: list[float]) -> float:
        return math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else 0.0


def watch_scoring_trajectory(case: unittest.TestCase, client, mission_id: str, wall_limit: float,
                             label: str, poll: float = 0.1):
    """Polls mission `mission_id` until it is terminal, adding a GetGroundTruth sample to a
    TrajectoryScore before each poll; past `wall_limit` s of wall time it cancels the
    mission and fails `case`. Returns (the terminal mission, the score)."""
    from youbot_client import mission_pb2

    terminal = (mission_pb2.SUCCEEDED, mission_pb2.FAILED, mission_pb2.CANCELED)
    score = TrajectoryScore()
    t0 = time.monotonic()
    while time.monotonic() - t0 < wall_limit:
        score.add(client.ground_truth())
        mission = client.get_mission(mission_id)
        if mission.state in terminal:
            return mission, score
        time.sleep(poll)
    client.cancel_mission(mission_id)
    case.fail(f"{label}: not finished after {wall_limit:.0f} s of wall time")
