"""Shared parts of the scripted remote test clients (clients/python/scenarios/).

A script connects to a server given by --target host:port (and --token), resets it to a
house or a seed, runs missions, scores them through GetGroundTruth and records checks in
a Report. The Report prints a pass/fail table, writes a JSON report (--report FILE) and
gives the exit code: 0 only if every check passed.

    ap = scenario_parser(__doc__)
    args = ap.parse_args()
    report = Report("my_scenario", args.target)
    with connect(args) as yb:
        run = report.run("default house")
        m = yb.explore(progress=progress(args))
        run.check("mission succeeded", m.state == mission_pb2.SUCCEEDED, state_name(m))
    return report.finish(args.report)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from typing import Any

from .client import DEFAULT_TARGET, Client, MissionSummary, YoubotError
from ._proto import mission_pb2

EXIT_PASSED = 0
EXIT_FAILED = 1
EXIT_ERROR = 2  # the scenario could not run (connection, bad arguments, RPC error)
EXIT_INTERRUPTED = 130


@dataclass
class Check:
    name: str
    passed: bool
    value: str = ""  # what was measured, human-readable
    limit: str = ""  # the bar it had to meet
    number: float | None = None  # the measured figure, for the JSON report


@dataclass
class Run:
    """One reset + mission sequence inside a scenario (a house, a seed)."""

    name: str
    checks: list[Check] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)
    missions: list[dict] = field(default_factory=list)
    error: str = ""

    def check(self, name: str, passed: bool, value: str = "", limit: str = "", number: float | None = None) -> bool:
        self.checks.append(Check(name, bool(passed), value, limit,
                                 None if number is None or not math.isfinite(number) else float(number)))
        return bool(passed)

    def at_least(self, name: str, value: float, bar: float, fmt: str = "{:.3f}", unit: str = "") -> bool:
        return self.check(name, value >= bar, fmt.format(value) + unit, ">= " + fmt.format(bar) + unit, value)

    def at_most(self, name: str, value: float, bar: float, fmt: str = "{:.3f}", unit: str = "") -> bool:
        return self.check(name, value <= bar, fmt.format(value) + unit, "<= " + fmt.format(bar) + unit, value)

    def mission(self, m: "mission_pb2.Mission") -> MissionSummary:
        s = MissionSummary.from_proto(m)
        d = asdict(s)
        d.pop("mission", None)
        self.missions.append(d)
        return s

    def fail(self, message: str) -> None:
        """The run could not go on (an RPC error): recorded as a failed check."""
        self.error = message
        self.check("run completed", False, message)

    @property
    def passed(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks) and not self.error


class Report:
    def __init__(self, scenario: str, target: str):
        self.scenario = scenario
        self.target = target
        self.runs: list[Run] = []
        self.started = time.time()
        self._t0 = time.monotonic()
        self.info: dict[str, Any] = {}

    def run(self, name: str) -> Run:
        r = Run(name)
        self.runs.append(r)
        return r

    @property
    def checks(self) -> list[tuple[Run, Check]]:
        return [(r, c) for r in self.runs for c in r.checks]

    @property
    def passed(self) -> bool:
        return bool(self.runs) and all(r.passed for r in self.runs)

    def table(self) -> str:
        rows = [("run", "check", "result", "value", "bar")]
        for r, c in self.checks:
            rows.append((r.name, c.name, "PASS" if c.passed else "FAIL", _cut(c.value), _cut(c.limit)))
        widths = [max(len(str(row[i])) for row in rows) for i in range(5)]
        lines = [f"{self.scenario} against {self.target}"]
        for i, row in enumerate(rows):
            lines.append("  " + "  ".join(str(v).ljust(widths[j]) for j, v in enumerate(row)).rstrip())
            if i == 0:
                lines.append("  " + "  ".join("-" * w for w in widths))
        for r in self.runs:
            if r.error:
                lines.append(f"  {r.name}: {r.error}")
        n_pass = sum(1 for _, c in self.checks if c.passed)
        n_fail = len(self.checks) - n_pass
        lines.append(f"{n_pass} passed, {n_fail} failed: {'PASSED' if self.passed else 'FAILED'}"
                     f" ({time.monotonic() - self._t0:.1f} s)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        n_pass = sum(1 for _, c in self.checks if c.passed)
        return {
            "scenario": self.scenario,
            "target": self.target,
            "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(self.started)),
            "wall_time": round(time.monotonic() - self._t0, 3),
            "passed": self.passed,
            "checks_passed": n_pass,
            "checks_failed": len(self.checks) - n_pass,
            "info": self.info,
            "runs": [{"name": r.name, "passed": r.passed, "error": r.error, "metrics": r.metrics,
                      "missions": r.missions, "checks": [asdict(c) for c in r.checks]} for r in self.runs],
        }

    def finish(self, report_path: str | None = None, out=None) -> int:
        """Prints the table, writes the JSON report and returns the exit code."""
        out = out or sys.stdout
        print(self.table(), file=out, flush=True)
        if report_path:
            folder = os.path.dirname(os.path.abspath(report_path))
            os.makedirs(folder, exist_ok=True)
            with open(report_path, "w", encoding="utf-8") as f:
                json.dump(self.to_dict(), f, indent=2)
                f.write("\n")
        return EXIT_PASSED if self.passed else EXIT_FAILED


def _cut(text: str, width: int = 48) -> str:
    text = str(text)
    return text if len(text) <= width else text[:width - 3] + "..."


def scenario_parser(doc: str | None) -> argparse.ArgumentParser:
    """--target, --token, --report, --no-progress/--progress, --timeout, --wait, --speed."""
    first = (doc or "").strip().splitlines()[0] if doc else None
    ap = argparse.ArgumentParser(description=first, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--target", default=os.environ.get("YOUBOT_TARGET", DEFAULT_TARGET),
                    help="server host:port (env YOUBOT_TARGET, default %(default)s)")
    ap.add_argument("--token", default=os.environ.get("YOUBOT_TOKEN"), help="bearer token (env YOUBOT_TOKEN)")
    ap.add_argument("--tls-ca", default=os.environ.get("YOUBOT_TLS_CA") or None, metavar="PEM",
                    help="connect with TLS, trusting this CA/certificate file (env YOUBOT_TLS_CA)")
    ap.add_argument("--report", metavar="FILE", help="write the JSON report to FILE")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--progress", action="store_true", help="a progress bar even when stderr is not a terminal")
    ap.add_argument("--timeout", type=float, default=900.0, metavar="S",
                    help="wall seconds a mission may take before the run fails (default %(default)s)")
    ap.add_argument("--wait", type=float, default=60.0, metavar="S",
                    help="how long to wait for the server to be SERVING (default %(default)s)")
    ap.add_argument("--speed", type=float, default=None, metavar="X",
                    help="set the sim's real-time factor first (0 = as fast as possible); default: leave it")
    return ap


def progress(args) -> bool:
    return bool(args.progress or (not args.no_progress and sys.stderr.isatty()))


def connect(args) -> Client:
    c = Client(args.target, token=args.token, timeout=30.0, tls_ca=args.tls_ca)
    try:
        c.wait_ready(timeout=args.wait)
    except BaseException:
        c.close()
        raise
    if args.speed is not None:
        c.set_speed(args.speed)
    return c


def state_name(m: "mission_pb2.Mission") -> str:
    name = mission_pb2.MissionState.Name(m.state)
    return f"{name}: {m.error}" if m.error else name


def error_text(e: YoubotError) -> str:
    return f"{e.code.name}: {e.message}" + (f" [{e.method}]" if e.method else "")


def run_seeds(ap: argparse.ArgumentParser, name: str, score, describe=lambda args: "") -> int:
    """A scenario over generated houses: adds --seeds to ap, parses the arguments, and for
    every seed resets the server to that house (in --mode) and calls score(yb, run, args).
    describe(args) adds to each run's name. A failed RPC fails that seed's run and the next
    seed goes on. Returns the exit code."""
    ap.add_argument("--seeds", default="1,2,3", help="seeds: '1,2,3' or '10-14' (default %(default)s)")
    args = ap.parse_args()
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as e:
        ap.error(str(e))
    report = Report(name, args.target)
    report.info["seeds"] = seeds

    def body():
        with connect(args) as yb:
            for seed in seeds:
                run = report.run(f"seed {seed}{describe(args)}" + (f" ({args.mode})" if args.mode else ""))
                try:
                    status = yb.reset(seed=seed, mode=args.mode, cancel_mission=True)
                    run.metrics["scenario_name"] = status.scenario_name
                    score(yb, run, args)
                except YoubotError as e:
                    run.fail(error_text(e))

    return run_scenario(report, args, body)


def parse_seeds(text: str) -> list[int]:
    """'3', '1,2,5' or '10-14' (inclusive) -> seeds."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            lo, hi = int(a), int(b)
            if hi < lo or hi - lo > 1000:
                raise ValueError(f"bad seed range {part!r}")
            seeds.extend(range(lo, hi + 1))
        else:
            seeds.append(int(part))
    for s in seeds:
        if not 0 <= s <= 0xFFFFFFFF:
            raise ValueError(f"seed {s} is outside [0, 4294967295]")
    if not seeds:
        raise ValueError("no seeds given")
    return seeds


def add_explore_args(ap: argparse.ArgumentParser, time_budget: float = 180.0) -> None:
    """The bars of an exploration run (DESIGN.md quality bars by default; the 180 s budget
    is the default house's)."""
    ap.add_argument("--mode", default=None, help="localization: GPS_ALWAYS, GPS_PERIODIC, NONE (a, b, c); default: the scenario's")
    ap.add_argument("--max-duration", type=float, default=300.0, metavar="S",
                    help="sim seconds after which the mission gives up (default %(default)s)")
    ap.add_argument("--min-coverage", type=float, default=0.99, metavar="F",
                    help="fraction of the reachable free area that must be mapped (default %(default)s)")
    ap.add_argument("--time-budget", type=float, default=time_budget, metavar="S",
                    help="sim seconds the exploration may take (default %(default)s)")
    ap.add_argument("--max-contacts", type=int, default=0, metavar="N",
                    help="robot-wall/table contacts allowed (default %(default)s)")
    ap.add_argument("--max-position-error", type=float, default=0.25, metavar="M",
                    help="final localization error allowed, m (default %(default)s)")


def score_explore(yb: Client, run: Run, args) -> "mission_pb2.Mission | None":
    """Runs one Explore on the current world and scores it through GetGroundTruth.
    MissionInterrupted (Ctrl-C) propagates after the mission was cancelled."""
    t_wall = time.monotonic()
    sim0 = yb.status().sim_time
    m = yb.explore(max_duration=args.max_duration, progress=progress(args), timeout=args.timeout)
    wall = time.monotonic() - t_wall
    truth = yb.ground_truth()
    s = run.mission(m)
    duration = m.explore.duration if m.WhichOneof("result") == "explore" else m.progress.elapsed
    run.check("mission succeeded", s.succeeded, state_name(m), "SUCCEEDED")
    run.at_least("coverage", truth.coverage * 100.0, args.min_coverage * 100.0, "{:.1f}", " %")
    run.at_most("wall contacts", float(truth.wall_contacts), float(args.max_contacts), "{:.0f}")
    run.at_most("sim duration", duration, args.time_budget, "{:.1f}", " s")
    run.at_most("position error", truth.position_error, args.max_position_error, "{:.3f}", " m")
    run.metrics.update({
        "coverage": truth.coverage,
        "mapped_free_area_m2": truth.mapped_free_area,
        "reachable_free_area_m2": truth.reachable_free_area,
        "explored_area_m2": m.explore.explored_area if m.WhichOneof("result") == "explore" else m.progress.coverage,
        "path_length_m": m.explore.path_length if m.WhichOneof("result") == "explore" else m.progress.distance_travelled,
        "sim_duration_s": duration,
        "wall_time_s": wall,
        "real_time_factor": (truth.sim_time - sim0) / wall if wall > 0 else 0.0,
        "wall_contacts": int(truth.wall_contacts),
        "contact_steps": int(truth.contact_steps),
        "position_error_m": truth.position_error,
        "heading_error_rad": truth.heading_error,
    })
    return m


MAX_TILT_DEG = 10.0


def add_transfer_args(ap: argparse.ArgumentParser) -> None:
    """The options and bars of a transfer run (DESIGN.md: every object on the target
    table, standing, none on the floor; from the hard table at least 80 % moved)."""
    ap.add_argument("--mode", default=None, help="localization: GPS_ALWAYS, GPS_PERIODIC, NONE (a, b, c); default: the scenario's")
    ap.add_argument("--source", default="EASY", help="EASY, HARD or a table id (default %(default)s)")
    ap.add_argument("--steps", action="store_true",
                    help="run Explore, IdentifyTables and TransferObjects one by one instead of one full-chain request")
    ap.add_argument("--min-moved", type=float, default=1.0, metavar="F",
                    help="share of the source table's objects that must end on the target, in any posture "
                         "(default %(default)s)")
    ap.add_argument("--min-standing", type=float, default=None, metavar="F",
                    help="share that must end standing on the target (default: --min-moved)")
    ap.add_argument("--max-tilt", type=float, default=MAX_TILT_DEG, metavar="DEG",
                    help="tilt from upright that still counts as standing (default %(default)s)")


def _table_names(truth, kind: int) -> list[str]:
    return [t.name for t in truth.tables if t.kind == kind]


def score_transfer(yb: Client, run: Run, args) -> "mission_pb2.Mission | None":
    """Transfers the objects of args.source onto the empty table of the current world and
    scores the result through GetGroundTruth. With args.steps it runs Explore and
    IdentifyTables first, else one full-chain TransferObjects. Records run.metrics and
    returns the transfer mission (None when an earlier step failed)."""
    from ._proto import common_pb2

    show = progress(args)
    before = yb.ground_truth()
    source = str(args.source).upper()
    kind = common_pb2.TableKind.Value(source) if source in ("EASY", "HARD") else None
    source_names = _table_names(before, kind) if kind is not None else []
    target_names = _table_names(before, common_pb2.EMPTY)
    on_source = [o.name for o in before.objects if o.on_table in source_names]
    run.metrics["objects_on_source"] = len(on_source)
    t_wall = time.monotonic()
    sim0 = before.sim_time
    phases: list[str] = []
    if args.steps:
        m = yb.explore(progress=show, timeout=args.timeout)
        run.mission(m)
        if not run.check("explore succeeded", m.state == mission_pb2.SUCCEEDED, state_name(m), "SUCCEEDED"):
            return None
        m = yb.identify_tables(progress=show, timeout=args.timeout)
        run.mission(m)
        if not run.check("tables identified", m.state == mission_pb2.SUCCEEDED, state_name(m), "SUCCEEDED"):
            return None
    m = yb.transfer_objects(args.source, full_chain=not args.steps, progress=show, timeout=args.timeout,
                            on_update=lambda u: phases.append(u.phase))
    wall = time.monotonic() - t_wall
    after = yb.ground_truth()
    s = run.mission(m)
    if not args.steps:
        run.check("full chain explored", any(p.startswith("exploring") for p in phases), "", "phase exploring: ...")
        run.check("full chain identified", any(p.startswith("identifying") for p in phases), "", "phase identifying: ...")
    run.check("mission succeeded", s.succeeded, state_name(m), "SUCCEEDED")
    r = m.transfer_objects
    max_tilt = math.radians(args.max_tilt)
    moved = [o for o in after.objects if o.on_table in target_names and not o.on_floor and o.name in on_source]
    standing = [o for o in moved if o.tilt < max_tilt]
    on_floor = [o.name for o in after.objects if o.on_floor]
    left = [o.name for o in after.objects if o.on_table in source_names]
    n = max(1, len(on_source))
    min_standing = args.min_moved if args.min_standing is None else args.min_standing
    run.at_least("objects on the target", len(moved) / n, args.min_moved, "{:.2f}")
    run.at_least("objects standing on the target", len(standing) / n, min_standing, "{:.2f}")
    run.at_most("objects on the floor", float(len(on_floor)), 0.0, "{:.0f}")
    run.check("source table empty", not left or args.min_moved < 1.0, ", ".join(left) or "empty", "empty")
    run.check("result agrees with ground truth", (r.moved, r.standing) == (len(moved), len(standing)),
              f"{r.moved} reported moved ({r.standing} standing), {len(moved)} true ({len(standing)} standing)",
              "equal")
    attempts = [o.attempts for o in r.objects]
    duration = m.finished_sim_time - m.created_sim_time
    run.metrics.update({
        "objects_moved_true": len(moved),
        "objects_moved_reported": r.moved,
        "objects_standing_true": len(standing),
        "objects_standing_reported": r.standing,
        "objects_failed_reported": r.failed,
        "objects_on_floor": len(on_floor),
        "objects_left_on_source": len(left),
        "first_try_grasps": sum(1 for a in attempts if a == 1),
        "grasp_attempts": sum(attempts),
        "mission_sim_s": duration,
        "sim_s_per_object": duration / n,
        "wall_time_s": wall,
        "real_time_factor": (after.sim_time - sim0) / wall if wall > 0 else 0.0,
        "max_tilt_deg": max((math.degrees(o.tilt) for o in after.objects if o.on_table in target_names), default=0.0),
        "reasons": [o.reason for o in r.objects if not o.moved],
        "placement_error_m": _placement_errors(r, after, on_source),
    })
    return m


def _placement_errors(result, truth, source_objects: list[str]) -> list[float]:
    """For each object the transfer set down (ObjectTransfer.placed_at, map frame), the
    distance in the plane to the true final position of the source object nearest it, with
    the map frame placed in the world by GroundTruth.map_origin_in_world (the GPS modes'
    frame; in NONE the start pose, so drift is included)."""
    origin = truth.map_origin_in_world
    c, s = math.cos(origin.yaw), math.sin(origin.yaw)
    objects = [o for o in truth.objects if o.name in source_objects]
    errors = []
    for o in result.objects:
        if not o.HasField("placed_at") or not objects:
            continue
        x = origin.x + c * o.placed_at.x - s * o.placed_at.y
        y = origin.y + s * o.placed_at.x + c * o.placed_at.y
        errors.append(min(math.hypot(t.pose.position.x - x, t.pose.position.y - y) for t in objects))
    return errors


def run_scenario(report: Report, args, body) -> int:
    """Runs body(run_holder) and turns Ctrl-C and RPC errors into a failed run: prints the
    table, writes the report and returns the exit code (0, 1, 2 or 130)."""
    from .client import MissionInterrupted

    try:
        body()
    except MissionInterrupted as e:
        _last_run(report).fail(f"interrupted: mission {e.mission.id} cancelled")
        report.finish(args.report)
        return EXIT_INTERRUPTED
    except YoubotError as e:
        _last_run(report).fail(error_text(e))
        report.finish(args.report)
        return EXIT_ERROR
    return report.finish(args.report)


def _last_run(report: Report) -> Run:
    return report.runs[-1] if report.runs else report.run("connect")
