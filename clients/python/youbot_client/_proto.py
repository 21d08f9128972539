"""Imports the generated youbot.v1 and grpc.health.v1 modules, generating them first when
youbot_client/_gen/ is missing or older than proto/ (see _codegen.py)."""

from __future__ import annotations

import os
import sys
import warnings

from . import _codegen


def _ensure_generated() -> str:
    out = _codegen.DEFAULT_OUT
    root = _codegen.proto_root_default()
    if _codegen.is_current(out, root):
        return out
    try:
        return _codegen.generate(out, root)
    except (_codegen.CodegenError, OSError) as e:
        if os.path.isdir(os.path.join(out, "youbot", "v1")):
            warnings.warn(f"youbot_client: using existing stubs, could not regenerate: {e}")
            return out
        raise ImportError(f"youbot_client: no generated stubs in {out} and generation failed: {e}") from e


GEN_DIR = _ensure_generated()
if GEN_DIR not in sys.path:
    sys.path.insert(0, GEN_DIR)

from youbot.v1 import common_pb2, dashboard_pb2, map_pb2, mission_pb2, robot_pb2, simulation_pb2  # noqa: E402
from youbot.v1 import map_pb2_grpc, mission_pb2_grpc, robot_pb2_grpc, simulation_pb2_grpc  # noqa: E402

try:  # grpcio-health-checking, when installed
    from grpc_health.v1 import health_pb2, health_pb2_grpc  # type: ignore  # noqa: E402
except ImportError:  # Debian's python3-grpcio ships without it: use the generated copy
    from yb_grpc_health import health_pb2, health_pb2_grpc  # noqa: E402

__all__ = [
    "GEN_DIR",
    "common_pb2",
    "dashboard_pb2",
    "map_pb2",
    "mission_pb2",
    "robot_pb2",
    "simulation_pb2",
    "map_pb2_grpc",
    "mission_pb2_grpc",
    "robot_pb2_grpc",
    "simulation_pb2_grpc",
    "health_pb2",
    "health_pb2_grpc",
]
