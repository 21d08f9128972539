#!/usr/bin/python3
"""Runs end-to-end test modules (plain unittest) against the real youbot-server binary.

    /usr/bin/python3 tests/e2e/run_e2e.py --server build/server/app/youbot-server [test_api test_token ...]

With no module names it runs every test_*.py beside this file. It prints one line per
test and closes with "N passed, N failed"; the exit code is 0 only if all passed.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


class _Result(unittest.TextTestResult):
    def startTest(self, test):
        self._t0 = time.monotonic()
        super().startTest(test)

    def _took(self):
        return f" ({time.monotonic() - self._t0:.1f} s)"

    def addSuccess(self, test):
        unittest.TestResult.addSuccess(self, test)
        self.stream.writeln(f"PASS {test.id()}{self._took()}")
        self.stream.flush()

    def addFailure(self, test, err):
        unittest.TestResult.addFailure(self, test, err)
        self.stream.writeln(f"FAIL {test.id()}{self._took()}")
        self.stream.flush()

    def addError(self, test, err):
        unittest.TestResult.addError(self, test, err)
        self.stream.writeln(f"ERROR {test.id()}{self._took()}")
        self.stream.flush()

    def addSkip(self, test, reason):
        unittest.TestResult.addSkip(self, test, reason)
        self.stream.writeln(f"SKIP {test.id()}: {reason}")
        self.stream.flush()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", help="youbot-server binary (default $YOUBOT_SERVER or a build folder)")
    ap.add_argument("modules", nargs="*", help="test modules, e.g. test_api")
    args = ap.parse_args()
    if args.server:
        os.environ["YOUBOT_SERVER"] = os.path.abspath(args.server)
    names = args.modules or sorted(f[:-3] for f in os.listdir(HERE) if f.startswith("test_") and f.endswith(".py"))
    loader = unittest.TestLoader()
    suite = unittest.TestSuite(loader.loadTestsFromName(n) for n in names)
    runner = unittest.TextTestRunner(stream=sys.stdout, verbosity=0, resultclass=_Result)
    t0 = time.monotonic()
    result = runner.run(suite)
    failed = len(result.failures) + len(result.errors)
    passed = result.testsRun - failed - len(result.skipped)
    print(f"e2e ({', '.join(names)}) in {time.monotonic() - t0:.1f} s")
    line = f"{passed} passed, {failed} failed"
    if result.skipped:
        line += f", {len(result.skipped)} skipped"
    print(line)
    return 0 if failed == 0 and result.testsRun > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
