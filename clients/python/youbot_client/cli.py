"""The youbot command line: `python3 -m youbot_client ...` or `clients/python/youbot ...`.

Global options go before the verb: --target HOST:PORT (env YOUBOT_TARGET), --token
(env YOUBOT_TOKEN), --timeout, --json. A failed call prints the gRPC status code and
message on stderr and exits 1; a mission that ends other than SUCCEEDED exits 3; Ctrl-C
during a mission cancels it and exits 130.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

from google.protobuf import json_format

from .client import DEFAULT_TARGET, Client, MissionInterrupted, YoubotError, parse_mode
from ._proto import common_pb2, mission_pb2

EXIT_RPC = 1
EXIT_USAGE = 2
EXIT_MISSION = 3
EXIT_INTERRUPTED = 130


def to_dict(msg, drop=()):
    d = json_format.MessageToDict(msg, preserving_proto_field_name=True, including_default_value_fields=True)
    for path in drop:
        cur = d
        keys = path.split(".")
        for k in keys[:-1]:
            cur = cur.get(k, {}) if isinstance(cur, dict) else {}
        if isinstance(cur, dict):
            cur.pop(keys[-1], None)
    return d


def emit(args, msg, human=None, drop=()):
    if args.json:
        print(json.dumps(to_dict(msg, drop) if not isinstance(msg, (dict, list)) else msg, indent=None))
    elif human is not None:
        print(human)
    else:
        print(json_format.MessageToJson(msg, preserving_proto_field_name=True, indent=2))


def deg(r: float) -> float:
    return math.degrees(r)


def fmt_state(s) -> str:
    p, v, c = s.estimated_pose, s.measured_velocity, s.commanded_velocity
    mode = common_pb2.LocalizationMode.Name(s.localization_mode)
    hits = sum(1 for r in s.scan.ranges if r < s.scan.range_max) if s.scan.ranges else 0
    lines = [
        f"sim time      {s.sim_time:.3f} s   (real-time factor {s.real_time_factor:.2f})",
        f"pose (est.)   x {p.x:+.3f} m  y {p.y:+.3f} m  yaw {deg(p.yaw):+.1f} deg   [{mode}]",
        f"velocity      fwd {v.forward:+.3f}  lat {v.lateral:+.3f} m/s  yaw {v.yaw_rate:+.3f} rad/s",
        f"command       fwd {c.forward:+.3f}  lat {c.lateral:+.3f} m/s  yaw {c.yaw_rate:+.3f} rad/s"
        + ("  (manual)" if s.manual_control else ""),
        f"arm           " + " ".join(f"{deg(j):+.1f}" for j in s.arm_joints) + " deg",
        f"gripper       {s.gripper_opening * 1000:.1f} mm" + (" (closed)" if s.gripper_closed else ""),
        f"lidar         {len(s.scan.ranges)} rays, {hits} hits",
        f"e-stop        " + (f"STOPPED: {s.emergency_reason}" if s.emergency_stopped else "clear"),
        f"mission       {s.active_mission_id or '-'}",
        f"tick          {s.autonomy_tick_ms:.2f} ms",
    ]
    return "\n".join(lines)


def fmt_status(s) -> str:
    speed = "as fast as possible" if s.speed == 0 else f"{s.speed:g}x"
    lines = [
        f"scenario      {s.scenario_name or '-'}",
        f"sim time      {s.sim_time:.3f} s",
        f"speed         {speed}   (measured {s.real_time_factor:.2f}x){'  PAUSED' if s.paused else ''}",
        f"localization  {common_pb2.LocalizationMode.Name(s.localization_mode)}",
        f"resets        {s.reset_count}",
        f"e-stop        {'STOPPED' if s.emergency_stopped else 'clear'}",
        f"mission       {s.active_mission_id or '-'}",
        f"viewers       {s.viewers}",
        f"tick          {s.autonomy_tick_ms:.2f} ms (p99 {s.autonomy_tick_p99_ms:.2f} ms)",
    ]
    if s.diverged:
        lines.append(f"DIVERGED      {s.divergence_reason}")
    return "\n".join(lines)


def fmt_truth(t) -> str:
    r, e = t.robot_pose, t.estimated_pose
    lines = [
        f"sim time      {t.sim_time:.3f} s",
        f"robot (true)  x {r.x:+.3f} m  y {r.y:+.3f} m  yaw {deg(r.yaw):+.1f} deg",
        f"estimate      x {e.x:+.3f} m  y {e.y:+.3f} m  yaw {deg(e.yaw):+.1f} deg"
        f"   error {t.position_error:.3f} m / {deg(t.heading_error):.2f} deg",
        f"wall contacts {t.wall_contacts} ({t.contact_steps} steps)",
    ]
    for tb in t.tables:
        lines.append(f"table         {tb.name:<12} {common_pb2.TableKind.Name(tb.kind):<6} "
                     f"({tb.x:+.2f}, {tb.y:+.2f}) r {tb.radius:.2f} m")
    for o in t.objects:
        where = o.on_table or ("floor" if o.on_floor else "-")
        p = o.pose.position
        lines.append(f"object        {o.name:<12} {common_pb2.ObjectShape.Name(o.shape):<8} "
                     f"({p.x:+.2f}, {p.y:+.2f}, {p.z:.2f}) tilt {deg(o.tilt):.0f} deg on {where}")
    return "\n".join(lines)


def fmt_mission(m) -> str:
    kind = mission_pb2.MissionKind.Name(m.kind)
    state = mission_pb2.MissionState.Name(m.state)
    p = m.progress
    s = f"{m.id}  {kind:<16} {state:<10} {100 * p.fraction:5.1f}%"
    if m.phase:
        s += f"  {m.phase}"
    if m.error:
        s += f"\n  error: {m.error}"
    which = m.WhichOneof("result")
    if which == "explore":
        r = m.explore
        s += f"\n  explored {r.explored_area:.1f} m², path {r.path_length:.1f} m, {r.duration:.1f} s sim"
    elif which == "identify_tables":
        for t in m.identify_tables.tables:
            s += f"\n  table {t.id} {common_pb2.TableKind.Name(t.kind)} at ({t.x:+.2f}, {t.y:+.2f})"
    elif which == "transfer_objects":
        r = m.transfer_objects
        s += f"\n  moved {r.moved} ({r.standing} standing), failed {r.failed}"
        for o in r.objects:
            how = ("moved, standing" if o.standing else "moved, lying") if o.moved else "failed"
            s += f"\n  object {o.index}: {how}, {o.attempts} grasp attempt(s)"
            if o.reason:
                s += f" ({o.reason})"
            if o.HasField("placed_at"):
                s += f"; set down at ({o.placed_at.x:+.3f}, {o.placed_at.y:+.3f}) in the map"
            if o.HasField("seen"):
                shape = common_pb2.ObjectShape.Name(o.seen.shape)
                s += f", seen at ({o.seen.x:+.3f}, {o.seen.y:+.3f}), {shape} {o.seen.size.z * 100:.1f} cm"
    return s


def ack_text(verb: str, ack) -> str:
    return f"{verb}: ok (sim time {ack.sim_time:.3f} s){' - ' + ack.message if ack.message else ''}"


# -- verbs -----------------------------------------------------------------------------

def cmd_health(c: Client, a) -> int:
    if a.wait:
        c.wait_ready(timeout=a.wait, service=a.service)
    status = c.health(a.service)
    emit(a, {"status": status}, status)
    return 0 if status == "SERVING" else EXIT_RPC


def cmd_state(c: Client, a) -> int:
    drop = () if a.scan else ("scan.ranges",)
    if not a.watch:
        s = c.state()
        emit(a, s, fmt_state(s), drop)
        return 0
    n = 0
    for s in c.stream_state(a.rate):
        if a.json:
            emit(a, s, drop=drop)
        else:
            p = s.estimated_pose
            print(f"{s.sim_time:10.3f} s  x {p.x:+.3f}  y {p.y:+.3f}  yaw {deg(p.yaw):+7.1f}  "
                  f"v {s.measured_velocity.forward:+.2f} {s.measured_velocity.lateral:+.2f} "
                  f"{s.measured_velocity.yaw_rate:+.2f}{'  E-STOP' if s.emergency_stopped else ''}", flush=True)
        n += 1
        if a.count and n >= a.count:
            break
    return 0


def cmd_drive(c: Client, a) -> int:
    ack = c.drive(a.forward, a.lateral, a.yaw_rate, a.duration)
    emit(a, ack, ack_text("drive", ack))
    return 0


def cmd_stop(c: Client, a) -> int:
    ack = c.stop()
    emit(a, ack, ack_text("stop", ack))
    return 0


def cmd_arm(c: Client, a) -> int:
    vals = [math.radians(v) for v in a.joints] if a.degrees else a.joints
    ack = c.set_arm(vals)
    emit(a, ack, ack_text("arm", ack))
    return 0


def cmd_gripper(c: Client, a) -> int:
    ack = c.gripper(a.action == "open")
    emit(a, ack, ack_text(f"gripper {a.action}", ack))
    return 0


def cmd_pan(c: Client, a) -> int:
    ack = c.set_casing_pan(math.radians(a.pan) if a.degrees else a.pan)
    emit(a, ack, ack_text("pan", ack))
    return 0


def cmd_reset(c: Client, a) -> int:
    noise = {k: v for k, v in (("lidar_range_stddev", a.lidar_noise), ("wheel_slip", a.wheel_slip),
                               ("depth_stddev", a.depth_noise), ("seed", a.noise_seed)) if v is not None}
    st = c.reset(seed=a.seed, scenario=a.scenario, scenario_path=a.scenario_path, mode=a.mode,
                 noise=noise or None, cancel_mission=a.cancel_mission)
    emit(a, st, "reset: ok\n" + fmt_status(st))
    return 0


def cmd_estop(c: Client, a) -> int:
    ack = c.estop(a.reason)
    emit(a, ack, ack_text("emergency stop", ack))
    return 0


def cmd_release(c: Client, a) -> int:
    ack = c.release_estop()
    emit(a, ack, ack_text("release", ack))
    return 0


def cmd_speed(c: Client, a) -> int:
    st = c.set_speed(a.speed)
    emit(a, st, fmt_status(st))
    return 0


def cmd_pause(c: Client, a) -> int:
    st = c.pause()
    emit(a, st, fmt_status(st))
    return 0


def cmd_resume(c: Client, a) -> int:
    st = c.resume()
    emit(a, st, fmt_status(st))
    return 0


def cmd_status(c: Client, a) -> int:
    st = c.status()
    emit(a, st, fmt_status(st))
    return 0


def cmd_truth(c: Client, a) -> int:
    t = c.ground_truth()
    emit(a, t, fmt_truth(t))
    return 0


def _finish_mission(a, m) -> int:
    emit(a, m, fmt_mission(m))
    return 0 if m.state == mission_pb2.SUCCEEDED else EXIT_MISSION


def _run_mission(c: Client, a, start) -> int:
    m = start()
    if a.no_wait:
        emit(a, m, fmt_mission(m))
        return 0
    try:
        show = a.progress or (not a.no_progress and not a.json and sys.stderr.isatty())
        m = c.watch(m.id, progress=show, timeout=a.mission_timeout)
    except MissionInterrupted as e:
        print(f"interrupted: mission {e.mission.id} {mission_pb2.MissionState.Name(e.mission.state)}", file=sys.stderr)
        return EXIT_INTERRUPTED
    return _finish_mission(a, m)


def cmd_explore(c: Client, a) -> int:
    return _run_mission(c, a, lambda: c.start_explore(a.max_duration, a.request_id))


def cmd_identify(c: Client, a) -> int:
    return _run_mission(c, a, lambda: c.start_identify_tables(a.explore_first, a.request_id))


def cmd_transfer(c: Client, a) -> int:
    return _run_mission(c, a, lambda: c.start_transfer_objects(a.source, a.target_table, a.full_chain, a.request_id))


def cmd_demo_drive(c: Client, a) -> int:
    return _run_mission(c, a, lambda: c.start_scripted_drive(a.speed_scale, a.request_id))


def cmd_mission(c: Client, a) -> int:
    if a.mission_cmd == "list":
        ms = c.list_missions(a.limit)
        if a.json:
            print(json.dumps([to_dict(m) for m in ms]))
        else:
            print("\n".join(fmt_mission(m) for m in ms) if ms else "no missions")
        return 0
    if a.mission_cmd == "get":
        m = c.get_mission(a.id)
        emit(a, m, fmt_mission(m))
        return 0
    if a.mission_cmd == "wait":
        return _finish_mission(a, c.wait_mission(a.id, a.wait_timeout))
    if a.mission_cmd == "watch":
        try:
            m = c.watch(a.id, progress=not a.json)
        except MissionInterrupted as e:
            print(f"interrupted: mission {e.mission.id} cancelled", file=sys.stderr)
            return EXIT_INTERRUPTED
        return _finish_mission(a, m)
    if a.mission_cmd == "cancel":
        m = c.cancel_mission(a.id or "")
        emit(a, m, fmt_mission(m))
        return 0
    raise AssertionError(a.mission_cmd)


def cmd_map(c: Client, a) -> int:
    if a.map_cmd == "export":
        files = c.export_map(a.path, a.format, a.name)
        emit(a, {"files": files}, "\n".join(f"wrote {f}" for f in files))
        return 0
    if a.map_cmd == "tables":
        ts = c.list_tables()
        if a.json:
            print(json.dumps([to_dict(t) for t in ts]))
        else:
            for t in ts:
                print(f"{t.id:<8} {common_pb2.TableKind.Name(t.kind):<6} ({t.x:+.2f}, {t.y:+.2f}) r {t.radius:.2f} "
                      f"conf {t.confidence:.2f}, {len(t.objects)} objects")
            if not ts:
                print("no tables identified")
        return 0
    maps = [c.get_map()] if a.map_cmd == "show" else c.stream_map(a.rate)
    n = 0
    for m in maps:
        info = {
            "version": m.version, "sim_time": m.sim_time, "width": m.width, "height": m.height,
            "resolution": m.resolution, "origin": list(m.origin),
            "known_free_m2": round(m.known_free_area(), 3),
            "occupied_cells": int(m.occupied().sum()), "unknown_cells": int(m.unknown().sum()),
            "frontiers": int(len(m.frontiers)), "path_points": int(len(m.path)),
        }
        if a.json:
            print(json.dumps(info), flush=True)
        else:
            print(f"map v{m.version} at {m.sim_time:.1f} s: {m.width}x{m.height} cells of {m.resolution:.3f} m, "
                  f"free {info['known_free_m2']:.1f} m², {info['occupied_cells']} occupied, "
                  f"{info['frontiers']} frontiers", flush=True)
        n += 1
        if a.map_cmd == "watch" and a.count and n >= a.count:
            break
    return 0


# -- parser ----------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="youbot", description="Drive and watch a youbot-server over gRPC.")
    ap.add_argument("--target", default=os.environ.get("YOUBOT_TARGET", DEFAULT_TARGET),
                    help="server address host:port (env YOUBOT_TARGET, default %(default)s)")
    ap.add_argument("--token", default=os.environ.get("YOUBOT_TOKEN"),
                    help="bearer token for calls that move the robot or change the sim (env YOUBOT_TOKEN)")
    ap.add_argument("--timeout", type=float, default=10.0, help="per-call deadline in s (default %(default)s)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of text")
    ap.add_argument("--tls", action="store_true", help="connect with TLS, trusting the system's CA roots")
    ap.add_argument("--tls-ca", default=os.environ.get("YOUBOT_TLS_CA") or None, metavar="PEM",
                    help="connect with TLS, trusting this CA/certificate file (env YOUBOT_TLS_CA)")
    sub = ap.add_subparsers(dest="verb", metavar="VERB")
    sub.required = True

    p = sub.add_parser("health", help="grpc.health.v1 check")
    p.add_argument("--wait", type=float, default=0.0, metavar="S", help="retry until SERVING, up to S seconds")
    p.add_argument("--service", default="", help="service name, default the whole server")
    p.set_defaults(fn=cmd_health)

    p = sub.add_parser("state", help="the robot's state (GetState, or StreamState with --watch)")
    p.add_argument("--watch", action="store_true", help="stream states")
    p.add_argument("--rate", type=float, default=5.0, help="stream rate in Hz (default %(default)s)")
    p.add_argument("--count", type=int, default=0, help="stop after N states (0 = until Ctrl-C)")
    p.add_argument("--scan", action="store_true", help="include lidar ranges in --json output")
    p.set_defaults(fn=cmd_state)

    p = sub.add_parser("drive", help="drive the base for a while, then stop")
    p.add_argument("-f", "--forward", type=float, default=0.0, help="m/s, |v| <= 0.8")
    p.add_argument("-l", "--lateral", type=float, default=0.0, help="m/s to the left, |v| <= 0.8")
    p.add_argument("-w", "--yaw-rate", type=float, default=0.0, help="rad/s, counter-clockwise, |w| <= 2")
    p.add_argument("-d", "--duration", type=float, default=1.0, help="s of wall time (default %(default)s)")
    p.set_defaults(fn=cmd_drive)

    p = sub.add_parser("stop", help="zero base velocity")
    p.set_defaults(fn=cmd_stop)

    p = sub.add_parser("arm", help="arm joint targets j1..j5")
    p.add_argument("joints", type=float, nargs=5)
    p.add_argument("--degrees", action="store_true", help="angles in degrees (default rad)")
    p.set_defaults(fn=cmd_arm)

    p = sub.add_parser("gripper", help="open or close the gripper")
    p.add_argument("action", choices=["open", "close"])
    p.set_defaults(fn=cmd_gripper)

    p = sub.add_parser("pan", help="point the depth sensor casing")
    p.add_argument("pan", type=float)
    p.add_argument("--degrees", action="store_true")
    p.set_defaults(fn=cmd_pan)

    p = sub.add_parser("reset", help="rebuild the world: default house, a seed or a scenario file")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--default", action="store_true", help="the default house (the default)")
    g.add_argument("--seed", type=int, help="a generated house")
    g.add_argument("--scenario", help="a local scenario JSON file (its text is sent)")
    g.add_argument("--scenario-path", help="a scenario file on the server's disk")
    p.add_argument("--mode", help="GPS_ALWAYS, GPS_PERIODIC or NONE (a, b, c)")
    p.add_argument("--lidar-noise", type=float, help="lidar range stddev, m")
    p.add_argument("--wheel-slip", type=float, help="relative wheel slip stddev")
    p.add_argument("--depth-noise", type=float, help="depth stddev, m")
    p.add_argument("--noise-seed", type=int, help="seed of the noise sources")
    p.add_argument("--cancel-mission", action="store_true", help="cancel a running mission first")
    p.set_defaults(fn=cmd_reset)

    p = sub.add_parser("estop", help="emergency stop (needs no token)")
    p.add_argument("--reason", default="cli", help="why (default %(default)s)")
    p.set_defaults(fn=cmd_estop)

    p = sub.add_parser("release", help="release the emergency stop")
    p.set_defaults(fn=cmd_release)

    p = sub.add_parser("speed", help="set the real-time factor (0 = as fast as possible)")
    p.add_argument("speed", type=float)
    p.set_defaults(fn=cmd_speed)

    sub.add_parser("pause", help="freeze sim time").set_defaults(fn=cmd_pause)
    sub.add_parser("resume", help="let sim time run").set_defaults(fn=cmd_resume)
    sub.add_parser("status", help="the simulation's status").set_defaults(fn=cmd_status)
    sub.add_parser("truth", help="simulator ground truth (evaluation only)").set_defaults(fn=cmd_truth)

    def mission_opts(p):
        p.add_argument("--request-id", default=None, help="idempotency key")
        p.add_argument("--no-wait", action="store_true", help="start and return at once")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
        p.add_argument("--progress", action="store_true", help="progress bar even when stderr is not a terminal")
        p.add_argument("--mission-timeout", type=float, default=None, metavar="S", help="stop watching after S s")

    p = sub.add_parser("explore", help="map the house; Ctrl-C cancels")
    p.add_argument("--max-duration", type=float, default=0.0, help="s of sim time, 0 = no limit")
    mission_opts(p)
    p.set_defaults(fn=cmd_explore)

    p = sub.add_parser("identify", help="find and classify the three tables")
    p.add_argument("--explore-first", action="store_true")
    mission_opts(p)
    p.set_defaults(fn=cmd_identify)

    p = sub.add_parser("transfer", help="move the objects of a table onto the empty one")
    p.add_argument("--source", default="EASY", help="EASY, HARD or a table id")
    p.add_argument("--target", dest="target_table", default="EMPTY", help="EMPTY or a table id")
    p.add_argument("--full-chain", action="store_true", help="explore and identify first when needed")
    mission_opts(p)
    p.set_defaults(fn=cmd_transfer)

    p = sub.add_parser("demo-drive", help="the scripted demo drive mission")
    p.add_argument("--speed-scale", type=float, default=0.0, help="(0, 1] scales the segment speeds")
    mission_opts(p)
    p.set_defaults(fn=cmd_demo_drive)

    p = sub.add_parser("mission", help="list, get, wait, watch or cancel missions")
    ms = p.add_subparsers(dest="mission_cmd", metavar="ACTION")
    ms.required = True
    q = ms.add_parser("list")
    q.add_argument("--limit", type=int, default=0)
    q = ms.add_parser("get")
    q.add_argument("id")
    q = ms.add_parser("wait")
    q.add_argument("id")
    q.add_argument("--timeout", dest="wait_timeout", type=float, default=0.0, help="s, 0 = the server's limit")
    q = ms.add_parser("watch")
    q.add_argument("id")
    q = ms.add_parser("cancel")
    q.add_argument("id", nargs="?", help="default: the running mission")
    p.set_defaults(fn=cmd_mission)

    p = sub.add_parser("map", help="show, watch, export the map, or list tables")
    mp = p.add_subparsers(dest="map_cmd", metavar="ACTION")
    mp.required = True
    mp.add_parser("show", help="summary of the latest map")
    q = mp.add_parser("watch", help="stream map summaries")
    q.add_argument("--rate", type=float, default=2.0)
    q.add_argument("--count", type=int, default=0)
    q = mp.add_parser("export", help="save PGM+YAML (ROS map_server) or PNG")
    q.add_argument("path", help="a folder, or a file name whose stem names the files (maps/house.pgm)")
    q.add_argument("--format", default="pgm", choices=["pgm", "png"])
    q.add_argument("--name", default=None, help="base file name (default from path, else 'map')")
    mp.add_parser("tables", help="tables of the last identification")
    p.set_defaults(fn=cmd_map)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    if getattr(args, "mode", None) is not None:
        try:
            parse_mode(args.mode)
        except ValueError as e:
            ap.error(str(e))
    client = Client(args.target, token=args.token, timeout=args.timeout, tls=args.tls, tls_ca=args.tls_ca)
    try:
        return args.fn(client, args)
    except YoubotError as e:
        print(f"error: {e.code.name} ({e.code.value[0]}): {e.message or 'no message'}"
              + (f" [{e.method}]" if e.method else ""), file=sys.stderr)
        return EXIT_RPC
    except BrokenPipeError:
        # The reader went away (`youbot state | head`): not an error.
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        return 0
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        client.close()


if __name__ == "__main__":
    sys.exit(main())
