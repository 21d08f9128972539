#!/usr/bin/env python3
"""Writes the seed corpus of ws_frame_fuzzer into corpus/ws_frame/ (run from anywhere).

Each seed is one mode byte and then what a client sends: 0x00 + a raw HTTP request (and
frames after it), or 0x01 + WebSocket client frames after an accepted upgrade.
"""
import json
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "ws_frame")
MASK = b"\x37\xfa\x21\x3d"


def frame(opcode: int, payload: bytes, fin: bool = True, masked: bool = True, rsv: int = 0) -> bytes:
    head = bytes([(0x80 if fin else 0) | (rsv << 4) | opcode])
    n = len(payload)
    bit = 0x80 if masked else 0
    if n < 126:
        head += bytes([bit | n])
    elif n < 65536:
        head += bytes([bit | 126]) + struct.pack(">H", n)
    else:
        head += bytes([bit | 127]) + struct.pack(">Q", n)
    if not masked:
        return head + payload
    return head + MASK + bytes(b ^ MASK[i % 4] for i, b in enumerate(payload))


def text(obj) -> bytes:
    return frame(0x1, json.dumps(obj).encode())


UPGRADE = (b"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nUpgrade: websocket\r\n"
           b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
           b"Sec-WebSocket-Version: 13\r\n\r\n")

SEEDS = {
    "raw_upgrade_estop": b"\x00" + UPGRADE + text({"command": "estop", "reason": "seed"}),
    "raw_get_index": b"\x00GET / HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_get_proto": b"\x00GET /proto/youbot/v1/robot.proto?v=1 HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_get_escaped": b"\x00GET /js/%6dain.js#top HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_get_traversal": b"\x00GET /%2e%2e/%2e%2e/etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_post_body": b"\x00POST /api/status HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello",
    "raw_upgrade_bad_version": b"\x00" + UPGRADE.replace(b"Version: 13", b"Version: 8"),
    "frames_commands": b"\x01" + b"".join([
        text({"token": "t", "command": "set_speed", "speed": 2, "id": "a1"}),
        text({"token": "t", "command": "reset", "seed": 7, "mode": "none", "cancel_mission": True}),
        text({"token": "t", "command": "start_explore", "max_duration": 30, "request_id": "r"}),
        text({"command": "cancel_mission", "mission_id": "m-1", "id": 5}),
    ]),
    "frames_fragmented": b"\x01" + frame(0x1, b'{"comm', fin=False) + frame(0x9, b"ping")
                         + frame(0x0, b'and": "pause"}'),
    "frames_binary_then_close": b"\x01" + frame(0x2, b"\x08\x01") + frame(0x8, b"\x03\xe8bye"),
    "frames_unmasked": b"\x01" + frame(0x1, b'{"command":"resume"}', masked=False),
    "frames_oversize_header": b"\x01" + bytes([0x81, 0xFF]) + struct.pack(">Q", 1 << 40) + MASK,
    "frames_reserved_bits": b"\x01" + frame(0x1, b"{}", rsv=4) + frame(0xB, b""),
    "frames_bad_utf8": b"\x01" + frame(0x1, b'{"command":"\xff\xfe"}'),
    "frames_not_json": b"\x01" + frame(0x1, b"[1, 2, {\"id\": null}") + frame(0x1, b"estop"),
}


def main() -> None:
    os.makedirs(OUT, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
