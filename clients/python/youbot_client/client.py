"""A typed wrapper around the youbot.v1 gRPC services.

    from youbot_client import Client
    with Client("127.0.0.1:50051", token="secret") as yb:
        print(yb.state().estimated_pose)
        yb.drive(forward=0.2, duration=2.0)
        mission = yb.explore()          # progress bar; Ctrl-C cancels the mission
        grid = yb.get_map().grid        # numpy int8, -1 unknown, 0..100 occupied

Every failed call raises YoubotError, which carries the gRPC status code and message.
"""

from __future__ import annotations

import math
import os
import time
import uuid
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Mapping, Sequence

import grpc
import numpy as np

from ._proto import (
    common_pb2,
    health_pb2,
    health_pb2_grpc,
    map_pb2,
    map_pb2_grpc,
    mission_pb2,
    mission_pb2_grpc,
    robot_pb2,
    robot_pb2_grpc,
    simulation_pb2,
    simulation_pb2_grpc,
)

DEFAULT_TARGET = "127.0.0.1:50051"
MissionCallback = Callable[["mission_pb2.Mission"], None]
DEAD_MAN_TIMEOUT = 0.5  # s: the server stops the base when no command came for this long
DRIVE_RESEND_PERIOD = 0.1  # s: how often drive() repeats its command, well inside the dead man

TERMINAL_STATES = frozenset({mission_pb2.SUCCEEDED, mission_pb2.FAILED, mission_pb2.CANCELED})

_MODE_ALIASES = {
    "a": common_pb2.GPS_ALWAYS,
    "b": common_pb2.GPS_PERIODIC,
    "c": common_pb2.NONE,
    "gps": common_pb2.GPS_ALWAYS,
    "periodic": common_pb2.GPS_PERIODIC,
    "slam": common_pb2.NONE,
}


class YoubotError(Exception):
    """A failed RPC: the gRPC status code, the server's message and the method."""

    def __init__(self, code: grpc.StatusCode, message: str, method: str = ""):
        self.code = code
        self.message = message
        self.method = method
        super().__init__(f"{code.name}: {message}" if message else code.name)

    @property
    def code_name(self) -> str:
        return self.code.name

    @classmethod
    def from_rpc(cls, err: grpc.RpcError, method: str = "") -> "YoubotError":
        code = err.code() if hasattr(err, "code") else grpc.StatusCode.UNKNOWN
        details = err.details() if hasattr(err, "details") else str(err)
        return cls(code or grpc.StatusCode.UNKNOWN, details or "", method)


class MissionInterrupted(KeyboardInterrupt):
    """Ctrl-C during a watched mission: the mission was asked to cancel. .mission is its last state."""

    def __init__(self, mission: "mission_pb2.Mission"):
        super().__init__(f"mission {mission.id} interrupted")
        self.mission = mission


def parse_mode(mode: Any) -> int:
    """LocalizationMode from an enum value or a name: GPS_ALWAYS, GPS_PERIODIC, NONE (or a, b, c)."""
    if mode is None:
        return common_pb2.LOCALIZATION_MODE_UNSPECIFIED
    if isinstance(mode, int):
        return mode
    key = str(mode).strip()
    if key.lower() in _MODE_ALIASES:
        return _MODE_ALIASES[key.lower()]
    try:
        return common_pb2.LocalizationMode.Value(key.upper())
    except ValueError:
        names = ", ".join(common_pb2.LocalizationMode.keys()[1:])
        raise ValueError(f"unknown localization mode {mode!r}: use one of {names} (or a, b, c)") from None


def parse_table_kind(kind: Any) -> int:
    if isinstance(kind, int):
        return kind
    try:
        return common_pb2.TableKind.Value(str(kind).strip().upper())
    except ValueError:
        raise ValueError(f"unknown table kind {kind!r}: use EMPTY, EASY or HARD") from None


def parse_map_format(fmt: Any) -> int:
    if isinstance(fmt, int):
        return fmt
    key = str(fmt).strip().lower()
    if key in ("pgm", "pgm_yaml", "pgm+yaml", "yaml", "ros"):
        return map_pb2.PGM_YAML
    if key == "png":
        return map_pb2.PNG
    raise ValueError(f"unknown map format {fmt!r}: use pgm or png")


@dataclass
class MapData:
    """One MapSnapshot as numpy arrays.

    grid[row, col] is ROS OccupancyGrid data: int8, -1 unknown, 0..100 occupied
    probability. Row 0 is the row at the origin, rows grow along +y of the map frame, so
    grid[::-1] is the picture seen from above with north up.
    """

    version: int
    sim_time: float
    resolution: float
    origin: tuple[float, float, float]
    grid: np.ndarray
    robot_pose: tuple[float, float, float]
    path: np.ndarray  # (N, 2) x, y in m
    frontiers: np.ndarray  # (N, 3) x, y, size in cells
    goal: tuple[float, float] | None
    tables: list = field(default_factory=list)
    snapshot: Any = None

    @classmethod
    def from_snapshot(cls, s: "map_pb2.MapSnapshot") -> "MapData":
        g = s.grid
        data = np.frombuffer(g.data, dtype=np.int8)
        if g.width * g.height and data.size == g.width * g.height:
            grid = data.reshape(g.height, g.width).copy()
        else:
            grid = np.full((g.height, g.width), -1, dtype=np.int8)
            n = min(data.size, grid.size)
            grid.reshape(-1)[:n] = data[:n]
        path = np.array([(p.x, p.y) for p in s.path], dtype=float).reshape(-1, 2)
        fr = np.array([(f.centroid.x, f.centroid.y, f.size) for f in s.frontiers], dtype=float).reshape(-1, 3)
        return cls(
            version=int(s.version),
            sim_time=s.sim_time,
            resolution=g.resolution,
            origin=(g.origin.x, g.origin.y, g.origin.yaw),
            grid=grid,
            robot_pose=(s.robot_pose.x, s.robot_pose.y, s.robot_pose.yaw),
            path=path,
            frontiers=fr,
            goal=(s.goal.x, s.goal.y) if s.goal_valid else None,
            tables=list(s.tables),
            snapshot=s,
        )

    @property
    def width(self) -> int:
        return int(self.grid.shape[1])

    @property
    def height(self) -> int:
        return int(self.grid.shape[0])

    def unknown(self) -> np.ndarray:
        return self.grid < 0

    def free(self, threshold: int = 25) -> np.ndarray:
        return (self.grid >= 0) & (self.grid < threshold)

    def occupied(self, threshold: int = 65) -> np.ndarray:
        return self.grid >= threshold

    def known_free_area(self, threshold: int = 25) -> float:
        return float(self.free(threshold).sum()) * self.resolution ** 2

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding map-frame point (x, y)."""
        ox, oy, oyaw = self.origin
        c, s = math.cos(-oyaw), math.sin(-oyaw)
        dx, dy = x - ox, y - oy
        u, v = c * dx - s * dy, s * dx + c * dy
        return int(math.floor(v / self.resolution)), int(math.floor(u / self.resolution))

    def cell_to_world(self, row: int, col: int) -> tuple[float, float]:
        """Map-frame centre of cell (row, col)."""
        ox, oy, oyaw = self.origin
        u, v = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        c, s = math.cos(oyaw), math.sin(oyaw)
        return ox + c * u - s * v, oy + s * u + c * v


@dataclass(frozen=True)
class MissionSummary:
    """A Mission as plain typed fields (the proto stays in .mission)."""

    id: str
    kind: str  # EXPLORE, IDENTIFY_TABLES, TRANSFER_OBJECTS, SCRIPTED_DRIVE
    state: str  # QUEUED, RUNNING, CANCELING, SUCCEEDED, FAILED, CANCELED
    phase: str
    fraction: float
    coverage: float  # m^2 of known free space
    distance_travelled: float  # m
    elapsed: float  # s of sim time
    error: str
    result: dict
    mission: Any = None

    @property
    def terminal(self) -> bool:
        return self.state in ("SUCCEEDED", "FAILED", "CANCELED")

    @property
    def succeeded(self) -> bool:
        return self.state == "SUCCEEDED"

    @classmethod
    def from_proto(cls, m: "mission_pb2.Mission") -> "MissionSummary":
        from google.protobuf import json_format

        which = m.WhichOneof("result")
        result = json_format.MessageToDict(getattr(m, which), preserving_proto_field_name=True) if which else {}
        p = m.progress
        return cls(id=m.id, kind=mission_pb2.MissionKind.Name(m.kind), state=mission_pb2.MissionState.Name(m.state),
                   phase=m.phase, fraction=p.fraction, coverage=p.coverage, distance_travelled=p.distance_travelled,
                   elapsed=p.elapsed, error=m.error, result=result, mission=m)


def _noise_config(noise: Any) -> "common_pb2.NoiseConfig | None":
    if noise is None:
        return None
    if isinstance(noise, common_pb2.NoiseConfig):
        return noise
    if isinstance(noise, Mapping):
        cfg = common_pb2.NoiseConfig()
        for k, v in noise.items():
            if v is None:
                continue
            if k not in common_pb2.NoiseConfig.DESCRIPTOR.fields_by_name:
                names = ", ".join(common_pb2.NoiseConfig.DESCRIPTOR.fields_by_name)
                raise ValueError(f"unknown noise field {k!r}: use {names}")
            setattr(cfg, k, v)
        return cfg
    raise TypeError("noise must be a dict or a NoiseConfig")


class Client:
    """A connection to one youbot-server. Thread-safe as gRPC channels are."""

    def __init__(self, target: str = DEFAULT_TARGET, token: str | None = None, timeout: float = 10.0,
                 channel: grpc.Channel | None = None, tls: bool = False, tls_ca: str | None = None,
                 tls_server_name: str | None = None):
        """tls / tls_ca: connect with TLS (a server started with --tls-cert/--tls-key),
        trusting the PEM CA file tls_ca, else the system's roots. tls_server_name
        overrides the name checked against the certificate."""
        self.target = target
        self.token = token or None
        self.timeout = timeout
        self.tls = bool(tls or tls_ca)
        self._own_channel = channel is None
        options = [
            ("grpc.max_receive_message_length", 64 * 1024 * 1024),
            ("grpc.enable_http_proxy", 0),
        ]
        if channel is not None:
            self.channel = channel
        elif self.tls:
            roots = None
            if tls_ca:
                with open(os.path.expanduser(tls_ca), "rb") as f:
                    roots = f.read()
            if tls_server_name:
                options.append(("grpc.ssl_target_name_override", tls_server_name))
            self.channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(root_certificates=roots), options)
        else:
            self.channel = grpc.insecure_channel(target, options=options)
        self.robot = robot_pb2_grpc.RobotServiceStub(self.channel)
        self.sim = simulation_pb2_grpc.SimulationServiceStub(self.channel)
        self.missions = mission_pb2_grpc.MissionServiceStub(self.channel)
        self.maps = map_pb2_grpc.MapServiceStub(self.channel)
        self.health_stub = health_pb2_grpc.HealthStub(self.channel)

    # -- plumbing -------------------------------------------------------------------
    def close(self) -> None:
        if self._own_channel:
            self.channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _metadata(self):
        return (("authorization", f"Bearer {self.token}"),) if self.token else None

    def _call(self, method, request, timeout: float | None = None):
        try:
            return method(request, timeout=self.timeout if timeout is None else timeout, metadata=self._metadata())
        except grpc.RpcError as e:
            raise YoubotError.from_rpc(e, _method_name(method)) from None

    def _stream(self, method, request, timeout: float | None = None) -> Iterator:
        call = method(request, timeout=timeout, metadata=self._metadata())
        try:
            for item in call:
                yield item
        except grpc.RpcError as e:
            raise YoubotError.from_rpc(e, _method_name(method)) from None
        finally:
            call.cancel()

    # -- health ---------------------------------------------------------------------
    def health(self, service: str = "", timeout: float | None = None) -> str:
        """grpc.health.v1 Check: 'SERVING', 'NOT_SERVING', ..."""
        r = self._call(self.health_stub.Check, health_pb2.HealthCheckRequest(service=service), timeout)
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    def wait_ready(self, timeout: float = 30.0, service: str = "") -> None:
        """Blocks until health says SERVING; raises YoubotError(DEADLINE_EXCEEDED) after timeout."""
        deadline = time.monotonic() + timeout
        last = "no answer"
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise YoubotError(grpc.StatusCode.DEADLINE_EXCEEDED,
                                  f"server at {self.target} not SERVING after {timeout:.0f} s ({last})", "health")
            try:
                status = self.health(service, timeout=min(2.0, max(0.1, left)))
                if status == "SERVING":
                    return
                last = status
            except YoubotError as e:
                last = str(e)
            time.sleep(min(0.1, max(0.0, deadline - time.monotonic())))

    # -- robot ----------------------------------------------------------------------
    def state(self) -> "robot_pb2.RobotState":
        return self._call(self.robot.GetState, robot_pb2.GetStateRequest())

    def stream_state(self, rate: float = 20.0, timeout: float | None = None) -> Iterator["robot_pb2.RobotState"]:
        """Yields states at up to `rate` Hz until the caller stops iterating."""
        return self._stream(self.robot.StreamState, robot_pb2.StreamStateRequest(max_rate_hz=rate), timeout)

    def set_velocity(self, forward: float = 0.0, lateral: float = 0.0, yaw_rate: float = 0.0) -> "robot_pb2.CommandAck":
        """One SetBaseVelocity; the base stops again after the 0.5 s dead man unless repeated."""
        req = robot_pb2.SetBaseVelocityRequest(
            velocity=common_pb2.Twist2D(forward=forward, lateral=lateral, yaw_rate=yaw_rate))
        return self._call(self.robot.SetBaseVelocity, req)

    def stop(self) -> "robot_pb2.CommandAck":
        return self.set_velocity(0.0, 0.0, 0.0)

    def drive(self, forward: float = 0.0, lateral: float = 0.0, yaw_rate: float = 0.0, duration: float = 1.0,
              period: float = DRIVE_RESEND_PERIOD) -> "robot_pb2.CommandAck":
        """Drives for `duration` s of wall time, resending every `period` s (inside the
        dead-man timeout), then stops. Returns the last acknowledgement."""
        if not (0 < period < DEAD_MAN_TIMEOUT):
            raise ValueError(f"period must be in (0, {DEAD_MAN_TIMEOUT}) s")
        if not (duration >= 0 and math.isfinite(duration)):
            raise ValueError("duration must be a finite number >= 0")
        end = time.monotonic() + duration
        ack = None
        try:
            while True:
                ack = self.set_velocity(forward, lateral, yaw_rate)
                left = end - time.monotonic()
                if left <= 0:
                    break
                time.sleep(min(period, left))
        finally:
            try:
                ack = self.stop()
            except YoubotError:
                if ack is None:
                    raise
        return ack

    def set_arm(self, positions: Sequence[float]) -> "robot_pb2.CommandAck":
        """Arm joint targets j1..j5 in rad."""
        return self._call(self.robot.SetArmJoints, robot_pb2.SetArmJointsRequest(positions=list(positions)))

    def gripper(self, open: bool) -> "robot_pb2.CommandAck":  # noqa: A002 - the proto's name
        return self._call(self.robot.SetGripper, robot_pb2.SetGripperRequest(open=bool(open)))

    def set_casing_pan(self, pan: float) -> "robot_pb2.CommandAck":
        return self._call(self.robot.SetCasingPan, robot_pb2.SetCasingPanRequest(pan=pan))

    def estop(self, reason: str = "") -> "robot_pb2.CommandAck":
        """Emergency stop: needs no token, cancels the mission, latches until released."""
        return self._call(self.robot.EmergencyStop, robot_pb2.EmergencyStopRequest(reason=reason))

    def release_estop(self) -> "robot_pb2.CommandAck":
        return self._call(self.robot.ReleaseEmergencyStop, robot_pb2.ReleaseEmergencyStopRequest())

    # -- simulation -----------------------------------------------------------------
    def reset(self, seed: int | None = None, scenario: str | None = None, mode: Any = None, noise: Any = None,
              scenario_path: str | None = None, cancel_mission: bool = False,
              timeout: float | None = 60.0) -> "simulation_pb2.SimulationStatus":
        """Rebuilds the world. Source, one of: seed (generated house); scenario (a local JSON
        file, whose text is sent, or a JSON document); scenario_path (a file on the
        server's disk); none of them = the default house. mode: GPS_ALWAYS, GPS_PERIODIC,
        NONE (or a, b, c). noise: dict of NoiseConfig fields."""
        sources = [x is not None for x in (seed, scenario, scenario_path)]
        if sum(sources) > 1:
            raise ValueError("give at most one of seed, scenario and scenario_path")
        req = simulation_pb2.ResetRequest(localization_mode=parse_mode(mode), cancel_mission=cancel_mission)
        if seed is not None:
            req.generated_seed = int(seed)
        elif scenario_path is not None:
            req.scenario_path = scenario_path
        elif scenario is not None and scenario != "default":
            text = scenario
            if not scenario.lstrip().startswith("{"):
                with open(os.path.expanduser(scenario), encoding="utf-8") as f:
                    text = f.read()
            req.scenario_json = text
        else:
            req.default_house = True
        cfg = _noise_config(noise)
        if cfg is not None:
            req.noise.CopyFrom(cfg)
        return self._call(self.sim.Reset, req, timeout).status

    def set_speed(self, speed: float) -> "simulation_pb2.SimulationStatus":
        return self._call(self.sim.SetSpeed, simulation_pb2.SetSpeedRequest(speed=speed))

    def pause(self) -> "simulation_pb2.SimulationStatus":
        return self._call(self.sim.Pause, simulation_pb2.PauseRequest())

    def resume(self) -> "simulation_pb2.SimulationStatus":
        return self._call(self.sim.Resume, simulation_pb2.ResumeRequest())

    def status(self) -> "simulation_pb2.SimulationStatus":
        return self._call(self.sim.GetStatus, simulation_pb2.GetStatusRequest())

    def ground_truth(self) -> "simulation_pb2.GroundTruth":
        return self._call(self.sim.GetGroundTruth, simulation_pb2.GetGroundTruthRequest())

    # -- missions -------------------------------------------------------------------
    def get_mission(self, mission_id: str) -> "mission_pb2.Mission":
        return self._call(self.missions.GetMission, mission_pb2.GetMissionRequest(id=mission_id))

    def list_missions(self, limit: int = 0) -> list:
        return list(self._call(self.missions.ListMissions, mission_pb2.ListMissionsRequest(limit=limit)).missions)

    def wait_mission(self, mission_id: str, timeout: float = 0.0) -> "mission_pb2.Mission":
        """Server-side wait: returns when terminal or after `timeout` s (0 = server limit)."""
        rpc_timeout = (timeout or 600.0) + 10.0
        return self._call(self.missions.WaitMission,
                          mission_pb2.WaitMissionRequest(id=mission_id, timeout=timeout), rpc_timeout)

    def cancel_mission(self, mission_id: str = "") -> "mission_pb2.Mission":
        """Cancels `mission_id`, or the running mission when empty."""
        if not mission_id:
            mission_id = self.state().active_mission_id
            if not mission_id:
                raise YoubotError(grpc.StatusCode.NOT_FOUND, "no mission is running; give a mission id", "CancelMission")
        return self._call(self.missions.CancelMission, mission_pb2.CancelMissionRequest(id=mission_id))

    def start_explore(self, max_duration: float = 0.0, request_id: str | None = None) -> "mission_pb2.Mission":
        req = mission_pb2.ExploreRequest(request_id=request_id or _request_id(), max_duration=max_duration)
        return self._call(self.missions.Explore, req)

    def start_identify_tables(self, explore_first: bool = False, request_id: str | None = None) -> "mission_pb2.Mission":
        req = mission_pb2.IdentifyTablesRequest(request_id=request_id or _request_id(), explore_first=explore_first)
        return self._call(self.missions.IdentifyTables, req)

    def start_transfer_objects(self, source: Any = "EASY", target: Any = "EMPTY", full_chain: bool = False,
                               request_id: str | None = None) -> "mission_pb2.Mission":
        req = mission_pb2.TransferObjectsRequest(request_id=request_id or _request_id(), full_chain=full_chain)
        if isinstance(source, str) and source.upper() not in ("EMPTY", "EASY", "HARD"):
            req.source_table_id = source
        else:
            req.source_kind = parse_table_kind(source)
        if isinstance(target, str) and target.upper() not in ("EMPTY", "EASY", "HARD"):
            req.target_table_id = target
        else:
            req.target_kind = parse_table_kind(target)
        return self._call(self.missions.TransferObjects, req)

    def start_scripted_drive(self, speed_scale: float = 0.0, request_id: str | None = None) -> "mission_pb2.Mission":
        req = mission_pb2.ScriptedDriveRequest(request_id=request_id or _request_id(), speed_scale=speed_scale)
        return self._call(self.missions.ScriptedDrive, req)

    def explore(self, max_duration: float = 0.0, request_id: str | None = None, progress: bool = True,
                timeout: float | None = None, on_update: MissionCallback | None = None) -> "mission_pb2.Mission":
        """Starts an exploration, watches it with a progress bar and returns the final Mission."""
        return self.watch(self.start_explore(max_duration, request_id).id, progress, timeout, on_update)

    def identify_tables(self, explore_first: bool = False, request_id: str | None = None, progress: bool = True,
                        timeout: float | None = None, on_update: MissionCallback | None = None) -> "mission_pb2.Mission":
        """Starts table identification, watches it and returns the final Mission."""
        return self.watch(self.start_identify_tables(explore_first, request_id).id, progress, timeout, on_update)

    def transfer_objects(self, source: Any = "EASY", target: Any = "EMPTY", full_chain: bool = False,
                         request_id: str | None = None, progress: bool = True,
                         timeout: float | None = None, on_update: MissionCallback | None = None) -> "mission_pb2.Mission":
        """Starts an object transfer (source EASY, HARD or a table id), watches it and returns the final Mission."""
        m = self.start_transfer_objects(source, target, full_chain, request_id)
        return self.watch(m.id, progress, timeout, on_update)

    def scripted_drive(self, speed_scale: float = 0.0, request_id: str | None = None, progress: bool = True,
                       timeout: float | None = None, on_update: MissionCallback | None = None) -> "mission_pb2.Mission":
        return self.watch(self.start_scripted_drive(speed_scale, request_id).id, progress, timeout, on_update)

    def watch(self, mission_id: str, progress: bool = True, timeout: float | None = None,
              on_update: MissionCallback | None = None) -> "mission_pb2.Mission":
        """Follows WatchMission until the mission is terminal and returns its last state.

        progress: a tqdm bar on stderr. timeout: wall seconds, None = no limit (then
        YoubotError DEADLINE_EXCEEDED; the mission goes on). Ctrl-C cancels the mission,
        waits briefly for it to end and raises MissionInterrupted. on_update(mission) is
        called for every update; a KeyboardInterrupt raised there counts as Ctrl-C."""
        bar = _Progress(progress)
        last = None
        try:
            try:
                for m in self._stream(self.missions.WatchMission, mission_pb2.WatchMissionRequest(id=mission_id),
                                      timeout):
                    last = m
                    bar.update(m)
                    if on_update:
                        on_update(m)
                    if m.state in TERMINAL_STATES:
                        break
            except KeyboardInterrupt:
                bar.note("cancelling mission (Ctrl-C)")
                try:
                    self._call(self.missions.CancelMission, mission_pb2.CancelMissionRequest(id=mission_id))
                    last = self.wait_mission(mission_id, timeout=15.0)
                except YoubotError:
                    pass
                except KeyboardInterrupt:
                    pass
                bar.update(last) if last is not None else None
                raise MissionInterrupted(last or mission_pb2.Mission(id=mission_id)) from None
            if last is None or last.state not in TERMINAL_STATES:
                # The stream ended early (server restart, network): ask once more.
                last = self.get_mission(mission_id)
            return last
        finally:
            bar.close()

    # -- map ------------------------------------------------------------------------
    def get_map(self) -> MapData:
        return MapData.from_snapshot(self._call(self.maps.GetMap, map_pb2.GetMapRequest()))

    def stream_map(self, rate: float = 2.0, timeout: float | None = None,
                   count: int | None = None) -> Iterator[MapData]:
        """Yields a MapData (numpy grid) for each snapshot, at up to `rate` Hz, while the map
        changes; stops after `count` snapshots when given, else when the caller stops."""
        n = 0
        stream = self._stream(self.maps.StreamMap, map_pb2.StreamMapRequest(max_rate_hz=rate), timeout)
        try:
            for s in stream:
                yield MapData.from_snapshot(s)
                n += 1
                if count is not None and n >= count:
                    return
        finally:
            stream.close()

    def summary(self, mission_id: str) -> MissionSummary:
        """GetMission as a MissionSummary."""
        return MissionSummary.from_proto(self.get_mission(mission_id))

    def list_tables(self) -> list:
        return list(self._call(self.maps.ListTables, map_pb2.ListTablesRequest()).tables)

    def export_map(self, path: str, format: Any = "pgm", name: str | None = None) -> list[str]:  # noqa: A002
        """Saves the map: PGM+YAML (ROS map_server) or PNG. `path` is a folder, or a file
        name whose stem names the files (maps/house.pgm -> maps/house.pgm + maps/house.yaml).
        Returns the paths written."""
        fmt = parse_map_format(format)
        path = os.path.expanduser(path)
        root, ext = os.path.splitext(path)
        if ext.lower() in (".pgm", ".yaml", ".yml", ".png"):
            folder, stem = os.path.dirname(root) or ".", os.path.basename(root)
        else:
            folder, stem = path, None
        name = name or stem or "map"
        os.makedirs(folder, exist_ok=True)
        req = map_pb2.ExportMapRequest(format=fmt, name=name)
        files: dict[str, bytearray] = {}
        sizes: dict[str, int] = {}
        for chunk in self._stream(self.maps.ExportMap, req, timeout=max(self.timeout, 60.0)):
            buf = files.setdefault(chunk.file_name, bytearray())
            sizes[chunk.file_name] = chunk.total_size
            end = chunk.offset + len(chunk.data)
            if len(buf) < end:
                buf.extend(b"\0" * (end - len(buf)))
            buf[chunk.offset:end] = chunk.data
        if not files:
            raise YoubotError(grpc.StatusCode.UNKNOWN, "ExportMap returned no data", "ExportMap")
        written = []
        for fname, data in files.items():
            if sizes.get(fname) and len(data) != sizes[fname]:
                raise YoubotError(grpc.StatusCode.DATA_LOSS,
                                  f"{fname}: got {len(data)} of {sizes[fname]} bytes", "ExportMap")
            out = os.path.join(folder, os.path.basename(fname))
            with open(out, "wb") as f:
                f.write(bytes(data))
            written.append(out)
        return sorted(written)


def _method_name(method) -> str:
    name = getattr(method, "_method", b"")
    if isinstance(name, bytes):
        name = name.decode(errors="replace")
    return str(name).rsplit("/", 1)[-1]


def _request_id() -> str:
    return uuid.uuid4().hex


class _Progress:
    """A tqdm bar over a mission's progress fraction; silent when disabled or without tqdm."""

    def __init__(self, enabled: bool):
        self.bar = None
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=1000, unit="‰", bar_format="{desc} {bar} {percentage:3.0f}% {elapsed}",
                                leave=True, dynamic_ncols=True)
            except ImportError:
                self.bar = None

    def update(self, m) -> None:
        if self.bar is None or m is None:
            return
        state = mission_pb2.MissionState.Name(m.state)
        kind = mission_pb2.MissionKind.Name(m.kind)
        desc = f"{kind.lower()} {state.lower()}"
        if m.phase:
            desc += f" · {m.phase}"
        p = m.progress
        extra = []
        if p.coverage:
            extra.append(f"{p.coverage:.1f} m²")
        if p.item_count:
            extra.append(f"object {p.item}/{p.item_count}" + (f", attempt {p.attempts}" if p.attempts else ""))
        if extra:
            desc += " (" + ", ".join(extra) + ")"
        self.bar.set_description_str(desc, refresh=False)
        target = int(round(1000 * max(0.0, min(1.0, p.fraction))))
        if m.state == mission_pb2.SUCCEEDED:
            target = 1000
        if target > self.bar.n:
            self.bar.update(target - self.bar.n)
        else:
            self.bar.refresh()

    def note(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
