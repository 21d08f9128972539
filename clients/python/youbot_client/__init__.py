"""youbot_client: a typed Python client for youbot-server's gRPC API (youbot.v1).

    from youbot_client import Client
    yb = Client("127.0.0.1:50051", token=None)
    yb.wait_ready()
    print(yb.state())

The protobuf and gRPC modules are generated from proto/ by the build, or on first import
when youbot_client/_gen/ is missing (see _codegen.py).
"""

from .client import (
    DEFAULT_TARGET,
    Client,
    MapData,
    MissionInterrupted,
    MissionSummary,
    YoubotError,
    parse_map_format,
    parse_mode,
    parse_table_kind,
)
from ._proto import (
    common_pb2,
    dashboard_pb2,
    map_pb2,
    mission_pb2,
    robot_pb2,
    simulation_pb2,
)

__all__ = [
    "DEFAULT_TARGET",
    "Client",
    "MapData",
    "MissionInterrupted",
    "MissionSummary",
    "YoubotError",
    "parse_map_format",
    "parse_mode",
    "parse_table_kind",
    "common_pb2",
    "dashboard_pb2",
    "map_pb2",
    "mission_pb2",
    "robot_pb2",
    "simulation_pb2",
]
__version__ = "0.1.0"
