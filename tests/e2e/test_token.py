"""End-to-end: a youbot-server started with --token. Calls that move the robot or change
the sim need `authorization: Bearer <token>`; reads, health and the e-stop stay open."""

from __future__ import annotations

import unittest

import grpc

from harness import Server, run_cli
from youbot_client import Client, YoubotError

TOKEN = "e2e-secret-token"


class TokenE2E(unittest.TestCase):
    server: Server

    @classmethod
    def setUpClass(cls):
        cls.server = Server(speed=0, token=TOKEN).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def assert_code(self, fn, code):
        with self.assertRaises(YoubotError) as cm:
            fn()
        self.assertEqual(cm.exception.code, code, str(cm.exception))
        self.assertTrue(cm.exception.message, "the error must say what to do")
        return cm.exception

    def test_moving_without_token_is_unauthenticated(self):
        with Client(self.server.target) as c:
            self.assert_code(lambda: c.set_velocity(forward=0.1), grpc.StatusCode.UNAUTHENTICATED)
            self.assert_code(lambda: c.reset(), grpc.StatusCode.UNAUTHENTICATED)
            self.assert_code(lambda: c.set_speed(1.0), grpc.StatusCode.UNAUTHENTICATED)
            self.assert_code(lambda: c.release_estop(), grpc.StatusCode.UNAUTHENTICATED)
            self.assert_code(lambda: c.gripper(True), grpc.StatusCode.UNAUTHENTICATED)
            self.assert_code(lambda: c.start_explore(), grpc.StatusCode.UNAUTHENTICATED)

    def test_wrong_token_is_refused(self):
        with Client(self.server.target, token="not-the-token") as c:
            for call in (lambda: c.set_velocity(forward=0.1), lambda: c.reset()):
                with self.assertRaises(YoubotError) as cm:
                    call()
                self.assertIn(cm.exception.code, (grpc.StatusCode.UNAUTHENTICATED, grpc.StatusCode.PERMISSION_DENIED),
                              str(cm.exception))

    def test_right_token_is_accepted(self):
        with Client(self.server.target, token=TOKEN) as c:
            c.set_velocity(forward=0.0)
            st = c.set_speed(0.0)
            self.assertEqual(st.speed, 0.0)

    def test_reads_health_and_estop_need_no_token(self):
        with Client(self.server.target) as c:
            self.assertEqual(c.health(), "SERVING")
            c.state()
            c.status()
            c.ground_truth()
            c.estop("token test")
            self.assertTrue(c.state().emergency_stopped)
        with Client(self.server.target, token=TOKEN) as c:
            c.release_estop()
            self.assertFalse(c.state().emergency_stopped)

    def test_cli_reports_the_status_code(self):
        r = run_cli(self.server.target, "drive", "--forward", "0.1", "--duration", "0.2")
        self.assertEqual(r.returncode, 1)
        self.assertIn("UNAUTHENTICATED", r.stderr)
        r = run_cli(self.server.target, "drive", "--forward", "0.0", "--duration", "0.2", token=TOKEN)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run_cli(self.server.target, "status", env_extra={"YOUBOT_TOKEN": TOKEN})
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run_cli(self.server.target, "speed", "0", env_extra={"YOUBOT_TOKEN": TOKEN})
        self.assertEqual(r.returncode, 0, r.stderr)


if __name__ == "__main__":
    unittest.main()
