"""End-to-end: youbot-server with --tls-cert/--tls-key (and a --token-file) serves gRPC and
the dashboard over TLS. A client that trusts the certificate works (library, CLI, a
scenario script and the Node example), the token rule still holds, a plaintext client gets
no answer, and bad TLS flags stop the server at start-up with exit code 2 and a message
naming the flag. The dashboard serves its page over HTTPS and its WebSocket over WSS
(binary DashboardFrames, commands answered), and refuses plaintext HTTP.

The key pair in tls/ is a self-signed test certificate for 127.0.0.1 and localhost; it
protects nothing."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import socket
import ssl
import struct
import subprocess
import tempfile
import unittest
import urllib.error
import urllib.request

import grpc

import harness
from harness import HERE, PYTHON, REPO, Server, cli_env, find_server, run_cli
from youbot_client import Client, YoubotError
from youbot_client._proto import dashboard_pb2

# With TLS the server announces "Dashboard: https://127.0.0.1:PORT/".
harness.HTTP_RE = re.compile(r"Dashboard: https?://127\.0\.0\.1:(\d+)/")
NODE = shutil.which("node")
NODE_DIR = os.path.join(REPO, "clients", "node")

CERT = os.path.join(HERE, "tls", "server.crt")
KEY = os.path.join(HERE, "tls", "server.key")
TOKEN = "tls-e2e-token"


class TlsE2E(unittest.TestCase):
    server: Server
    tmp: tempfile.TemporaryDirectory

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        token_file = os.path.join(cls.tmp.name, "token")
        with open(token_file, "w", encoding="utf-8") as f:
            f.write(TOKEN + "\n")
        cls.server = Server(speed=0, tls_ca=CERT, extra_args=(
            "--tls-cert", CERT, "--tls-key", KEY, "--token-file", token_file)).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.tmp.cleanup()

    def test_the_server_announces_tls(self):
        self.assertIn("(TLS)", self.server.output())

    def test_a_client_trusting_the_certificate_works_and_the_token_holds(self):
        with Client(self.server.target, tls_ca=CERT, token=TOKEN) as c:
            self.assertEqual(c.health(), "SERVING")
            self.assertGreaterEqual(c.state().sim_time, 0)
            ack = c.set_velocity(0.1, 0, 0)
            self.assertGreaterEqual(ack.sim_time, 0)
            c.stop()
        with Client(self.server.target, tls_ca=CERT) as c:
            with self.assertRaises(YoubotError) as cm:
                c.set_velocity(0.1, 0, 0)
            self.assertEqual(cm.exception.code, grpc.StatusCode.UNAUTHENTICATED)
        with Client(self.server.target, tls_ca=CERT, token="wrong") as c:
            with self.assertRaises(YoubotError) as cm:
                c.set_speed(0)
            self.assertEqual(cm.exception.code, grpc.StatusCode.UNAUTHENTICATED)

    def test_a_plaintext_client_gets_no_answer(self):
        with Client(self.server.target, timeout=3.0) as c:
            with self.assertRaises(YoubotError) as cm:
                c.state()
            self.assertIn(cm.exception.code, (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED))

    def test_a_client_without_the_certificate_is_refused(self):
        # The system's roots do not hold the self-signed test certificate.
        with Client(self.server.target, tls=True, timeout=3.0) as c:
            with self.assertRaises(YoubotError) as cm:
                c.state()
            self.assertIn(cm.exception.code, (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED))

    def test_cli_and_scenario_script_over_tls(self):
        r = run_cli(self.server.target, "--tls-ca", CERT, "--json", "status")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("sim_time", json.loads(r.stdout))
        r = run_cli(self.server.target, "status", env_extra={"YOUBOT_TLS_CA": CERT})
        self.assertEqual(r.returncode, 0, r.stderr)
        report = os.path.join(self.tmp.name, "demo.json")
        p = subprocess.run([PYTHON, os.path.join(REPO, "clients", "python", "scenarios", "demo_drive.py"),
                            "--target", self.server.target, "--tls-ca", CERT, "--token", TOKEN,
                            "--no-progress", "--report", report],
                           capture_output=True, text=True, timeout=300, env=cli_env(), stdin=subprocess.DEVNULL)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        with open(report, encoding="utf-8") as f:
            self.assertTrue(json.load(f)["passed"])


def tls_context() -> ssl.SSLContext:
    """A client context that trusts only the test certificate."""
    ctx = ssl.create_default_context(cafile=CERT)
    ctx.check_hostname = True
    return ctx


class WssClient:
    """A minimal RFC 6455 client over TLS: upgrade, read server frames, send masked text."""

    def __init__(self, port: int, timeout: float = 10.0):
        raw = socket.create_connection(("127.0.0.1", port), timeout=timeout)
        self.sock = tls_context().wrap_socket(raw, server_hostname="127.0.0.1")
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           f"Sec-WebSocket-Version: 13\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head and len(head) < 16384:
            chunk = self.sock.recv(1)
            if not chunk:
                break
            head += chunk
        self.status_line = head.split(b"\r\n", 1)[0].decode(errors="replace")

    def _read_exact(self, n: int) -> bytes:
        out = b""
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            if not chunk:
                raise ConnectionError("the server closed the WebSocket")
            out += chunk
        return out

    def read_frame(self) -> tuple[int, bytes]:
        b0, b1 = self._read_exact(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack("!H", self._read_exact(2))[0]
        elif n == 127:
            n = struct.unpack("!Q", self._read_exact(8))[0]
        return b0 & 0x0F, self._read_exact(n)

    def send_text(self, text: str) -> None:
        data = text.encode()
        mask = os.urandom(4)
        assert len(data) < 126
        self.sock.sendall(bytes([0x81, 0x80 | len(data)]) + mask +
                          bytes(c ^ mask[i % 4] for i, c in enumerate(data)))

    def close(self) -> None:
        self.sock.close()


class DashboardTlsE2E(unittest.TestCase):
    """The dashboard with the gRPC certificate: HTTPS and WSS only."""

    server: Server

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=1, tls_ca=CERT, extra_args=("--tls-cert", CERT, "--tls-key", KEY)).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def url(self, path: str) -> str:
        return f"https://127.0.0.1:{self.server.http_port}{path}"

    def test_the_server_announces_an_https_dashboard(self):
        self.assertIn(f"Dashboard: https://127.0.0.1:{self.server.http_port}/", self.server.output())

    def test_the_page_and_the_status_are_served_over_https(self):
        with urllib.request.urlopen(self.url("/"), context=tls_context(), timeout=10) as r:
            self.assertEqual(r.status, 200)
            page = r.read().decode()
        self.assertIn("js/main.js", page)
        with urllib.request.urlopen(self.url("/js/connection.js"), context=tls_context(), timeout=10) as r:
            self.assertIn("wss:", r.read().decode())  # the page picks wss:// under https://
        with urllib.request.urlopen(self.url("/api/status"), context=tls_context(), timeout=10) as r:
            status = json.loads(r.read().decode())
        self.assertIn("status", status)
        self.assertFalse(status["auth"]["token_required"])

    def test_an_untrusting_client_is_refused(self):
        with self.assertRaises(urllib.error.URLError) as cm:
            urllib.request.urlopen(self.url("/"), context=ssl.create_default_context(), timeout=10)
        self.assertIsInstance(cm.exception.reason, ssl.SSLCertVerificationError)

    def test_plain_http_gets_no_page(self):
        with socket.create_connection(("127.0.0.1", self.server.http_port), timeout=10) as s:
            s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            got = b""
            try:
                while len(got) < 65536:
                    chunk = s.recv(4096)
                    if not chunk:
                        break
                    got += chunk
            except (ConnectionResetError, socket.timeout):
                pass
        self.assertNotIn(b"HTTP/1.1 200", got)
        self.assertNotIn(b"js/main.js", got)

    def test_the_websocket_streams_frames_over_wss_and_answers_commands(self):
        ws = WssClient(self.server.http_port)
        try:
            self.assertIn(" 101 ", ws.status_line)
            kinds: set[str] = set()
            reply = None
            ws.send_text(json.dumps({"id": "t1", "command": "set_speed", "speed": 1}))
            for _ in range(2000):  # bounded: frames arrive at about 80 per second
                opcode, payload = ws.read_frame()
                if opcode != 2:
                    continue
                frame = dashboard_pb2.DashboardFrame()
                frame.ParseFromString(payload)
                kind = frame.WhichOneof("payload")
                kinds.add(kind)
                if kind == "reply":
                    reply = frame.reply
                if {"scene", "history", "poses", "state"} <= kinds and reply is not None:
                    break
            self.assertLessEqual({"scene", "history", "poses", "state"}, kinds)
            self.assertIsNotNone(reply)
            self.assertEqual(reply.id, "t1")
            self.assertTrue(reply.ok, reply.message)
        finally:
            ws.close()

    @unittest.skipUnless(NODE and os.path.isdir(os.path.join(NODE_DIR, "node_modules")),
                         "node or clients/node/node_modules missing (make deps)")
    def test_the_node_example_runs_a_mission_over_tls(self):
        def node(*args: str, env_extra: dict[str, str] | None = None) -> subprocess.CompletedProcess:
            env = {k: v for k, v in os.environ.items() if k != "YOUBOT_TLS_CA"}
            env.update(env_extra or {})
            return subprocess.run([NODE, os.path.join(NODE_DIR, "youbot_example.js"), "--target",
                                   self.server.target, "--timeout", "120", *args],
                                  capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL,
                                  cwd=NODE_DIR, env=env)

        r = node("--tls-ca", CERT, "--mission", "scripted_drive")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertRegex(r.stdout, r"(?m)^state sim_time=\d+\.\d+ pose x=")
        self.assertRegex(r.stdout, r"final mission \S+ SCRIPTED_DRIVE SUCCEEDED")
        r = node("--mission", "scripted_drive", env_extra={"YOUBOT_TLS_CA": CERT})
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertRegex(r.stdout, r"final mission \S+ SCRIPTED_DRIVE SUCCEEDED")
        # Plaintext against the TLS port, and TLS trusting only the system roots, fail.
        for args in ((), ("--tls",)):
            r = node("--mission", "scripted_drive", *args)
            self.assertEqual(r.returncode, 1, f"{args}: {r.stdout}{r.stderr}")
            self.assertIn("cannot reach", r.stderr, f"{args}: {r.stderr}")
        r = node("--tls-ca", os.path.join(HERE, "tls", "missing.crt"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--tls-ca", r.stderr)


class TlsFlagsE2E(unittest.TestCase):
    def start(self, *args):
        return subprocess.run([find_server(), "--grpc-port", "0", "--http-port", "-1", *args],
                              capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL, cwd=REPO)

    def test_bad_tls_flags_stop_the_server_with_a_message(self):
        with tempfile.TemporaryDirectory() as d:
            not_pem = os.path.join(d, "x.pem")
            with open(not_pem, "w", encoding="utf-8") as f:
                f.write("hello\n")
            cases = [
                ((["--tls-cert", CERT]), "--tls-key"),
                ((["--tls-key", KEY]), "--tls-cert"),
                ((["--tls-cert", os.path.join(d, "missing.crt"), "--tls-key", KEY]), "--tls-cert"),
                ((["--tls-cert", not_pem, "--tls-key", KEY]), "--tls-cert"),
                ((["--tls-cert", CERT, "--tls-key", CERT]), "--tls-key"),
            ]
            for args, flag in cases:
                r = self.start(*args)
                self.assertEqual(r.returncode, 2, f"{args}: {r.stdout}{r.stderr}")
                self.assertIn(flag, r.stderr, f"{args}: {r.stderr}")


if __name__ == "__main__":
    unittest.main()
