"""Generates the Python protobuf and gRPC modules of youbot.v1 into youbot_client/_gen/.

Run by the build (clients/python/CMakeLists.txt) and, when the folder is missing or stale,
on the first import of youbot_client. It can also be run by hand:

    /usr/bin/python3 clients/python/youbot_client/_codegen.py [--proto-root DIR] [--out DIR]

Output layout (the folder goes on sys.path, because generated modules import each other
as ``youbot.v1.xxx_pb2``):

    _gen/youbot/v1/{common,robot,simulation,map,mission,dashboard}_pb2[_grpc].py
    _gen/yb_grpc_health/health_pb2[_grpc].py   grpc.health.v1, for grpcio without grpc_health
    _gen/.stamp                                hash of the inputs
    _gen/.lock                                 held while generating

Generators, first that works: the system protoc with grpc_python_plugin (Debian
protobuf-compiler and protobuf-compiler-grpc), then ``python3 -m grpc_tools.protoc``.
Debian's python3-grpc-tools bundles protoc 3.5, which rejects proto3 ``optional`` fields;
that is why it is not the first choice.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "_gen")
DEFAULT_PROTO_ROOT = os.path.normpath(os.path.join(HERE, "..", "..", "..", "proto"))
SYSTEM_HEALTH_PROTO = "/usr/share/grpc-proto/grpc/health/v1/health.proto"
HEALTH_PACKAGE = "yb_grpc_health"

# grpc.health.v1 as published by gRPC, used when grpc-proto is not installed.
_HEALTH_PROTO_FALLBACK = """syntax = "proto3";
package grpc.health.v1;
message HealthCheckRequest { string service = 1; }
message HealthCheckResponse {
  enum ServingStatus { UNKNOWN = 0; SERVING = 1; NOT_SERVING = 2; SERVICE_UNKNOWN = 3; }
  ServingStatus status = 1;
}
service Health {
  rpc Check(HealthCheckRequest) returns (HealthCheckResponse);
  rpc Watch(HealthCheckRequest) returns (stream HealthCheckResponse);
}
"""


class CodegenError(RuntimeError):
    pass


def proto_root_default() -> str:
    return os.environ.get("YOUBOT_PROTO_DIR") or DEFAULT_PROTO_ROOT


def youbot_protos(proto_root: str) -> list[str]:
    d = os.path.join(proto_root, "youbot", "v1")
    if not os.path.isdir(d):
        return []
    return sorted(os.path.join("youbot", "v1", f) for f in os.listdir(d) if f.endswith(".proto"))


def health_proto_text() -> str:
    try:
        with open(SYSTEM_HEALTH_PROTO, encoding="utf-8") as f:
            return f.read()
    except OSError:
        return _HEALTH_PROTO_FALLBACK


def inputs_hash(proto_root: str) -> str:
    h = hashlib.sha256()
    for rel in youbot_protos(proto_root):
        h.update(rel.encode())
        with open(os.path.join(proto_root, rel), "rb") as f:
            h.update(f.read())
    h.update(health_proto_text().encode())
    with open(os.path.abspath(__file__), "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def is_current(out_dir: str, proto_root: str) -> bool:
    """True when out_dir holds modules generated from the protos now in proto_root."""
    stamp = os.path.join(out_dir, ".stamp")
    try:
        with open(stamp, encoding="utf-8") as f:
            have = f.read().strip()
    except OSError:
        return False
    if not youbot_protos(proto_root):
        return True  # no sources to compare against: trust what was generated
    return have == inputs_hash(proto_root)


def _run_protoc(includes: list[str], out: str, files: list[str]) -> None:
    """Runs the first working generator; raises CodegenError with every failure."""
    errors = []
    protoc = shutil.which("protoc")
    plugin = shutil.which("grpc_python_plugin")
    if protoc and plugin:
        cmd = [protoc, *[f"-I{i}" for i in includes], f"--python_out={out}", f"--grpc_python_out={out}",
               f"--plugin=protoc-gen-grpc_python={plugin}", *files]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode == 0:
            return
        errors.append(f"protoc + grpc_python_plugin: {r.stderr.strip()}")
    else:
        errors.append("protoc or grpc_python_plugin not found (Debian: protobuf-compiler, protobuf-compiler-grpc)")
    cmd = [sys.executable, "-m", "grpc_tools.protoc", *[f"-I{i}" for i in includes],
           f"--python_out={out}", f"--grpc_python_out={out}", *files]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode == 0:
        return
    errors.append(f"grpc_tools.protoc: {(r.stderr or r.stdout).strip()}")
    raise CodegenError("could not generate the gRPC stubs:\n  " + "\n  ".join(errors))


@contextlib.contextmanager
def _lock(path: str):
    import fcntl

    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def generate(out_dir: str = DEFAULT_OUT, proto_root: str | None = None, force: bool = False) -> str:
    """Generates the modules into out_dir unless they are current. Returns out_dir.

    Everything, the lock and the scratch folders included, stays inside out_dir, and the
    new modules replace the old ones only once all of them compiled."""
    proto_root = proto_root or proto_root_default()
    out_dir = os.path.abspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    with _lock(os.path.join(out_dir, ".lock")):
        if not force and is_current(out_dir, proto_root):
            return out_dir
        files = youbot_protos(proto_root)
        if not files:
            raise CodegenError(f"no youbot/v1/*.proto under {proto_root} (set YOUBOT_PROTO_DIR)")
        tmp = tempfile.mkdtemp(prefix=".tmp-", dir=out_dir)
        trash = tempfile.mkdtemp(prefix=".old-", dir=out_dir)
        try:
            _run_protoc([proto_root], tmp, [os.path.join(proto_root, f) for f in files])
            hsrc = os.path.join(tmp, ".health-src")
            os.makedirs(os.path.join(hsrc, HEALTH_PACKAGE))
            hproto = os.path.join(hsrc, HEALTH_PACKAGE, "health.proto")
            with open(hproto, "w", encoding="utf-8") as f:
                f.write(health_proto_text())
            _run_protoc([hsrc], tmp, [hproto])
            for pkg in ("youbot", os.path.join("youbot", "v1"), HEALTH_PACKAGE):
                open(os.path.join(tmp, pkg, "__init__.py"), "a").close()
            with open(os.path.join(tmp, ".stamp"), "w", encoding="utf-8") as f:
                f.write(inputs_hash(proto_root) + "\n")
            stamp = os.path.join(out_dir, ".stamp")
            if os.path.exists(stamp):
                os.remove(stamp)
            for name in ("youbot", HEALTH_PACKAGE):
                dst = os.path.join(out_dir, name)
                if os.path.exists(dst):
                    os.rename(dst, os.path.join(trash, name))
                os.rename(os.path.join(tmp, name), dst)
            os.rename(os.path.join(tmp, ".stamp"), stamp)
            os.chmod(out_dir, 0o755)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
            shutil.rmtree(trash, ignore_errors=True)
    return out_dir


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Generate youbot_client's gRPC stubs from proto/.")
    ap.add_argument("--proto-root", default=None, help="folder holding youbot/v1/*.proto")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output folder (default: youbot_client/_gen)")
    ap.add_argument("--force", action="store_true", help="regenerate even when current")
    args = ap.parse_args(argv)
    try:
        out = generate(args.out, args.proto_root, force=args.force)
    except CodegenError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"youbot_client stubs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
