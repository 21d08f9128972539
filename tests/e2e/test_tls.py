"""End-to-end: youbot-server with --tls-cert/--tls-key (and a --token-file) serves gRPC over
TLS. A client that trusts the certificate works (library, CLI and a scenario script), the
token rule still holds, a plaintext client gets no answer, and bad TLS flags stop the
server at start-up with exit code 2 and a message naming the flag.

The key pair in tls/ is a self-signed test certificate for 127.0.0.1 and localhost; it
protects nothing."""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import unittest

import grpc

from harness import HERE, PYTHON, REPO, Server, cli_env, find_server, run_cli
from youbot_client import Client, YoubotError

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
