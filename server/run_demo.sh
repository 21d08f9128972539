#!/usr/bin/env bash
# `make run`: starts youbot-server on the default house at real time, waits until it is
# healthy, prints the dashboard URL and the gRPC address, runs the demo mission (explore,
# identify the tables, transfer the easy table's objects onto the empty one, scored by
# clients/python/scenarios/transfer_default_house.py), then keeps the server in the
# foreground until Ctrl-C, which stops it cleanly. When the server has no transfer
# behaviour built in yet, the demo explores and identifies and says so.
#
# Env: BUILD_DIR (default build), GRPC_PORT (50051), HTTP_PORT (8080), YOUBOT_SERVER (the
# binary, default: found under BUILD_DIR), YOUBOT_TOKEN (optional --token),
# DEMO (1 = the full demo mission, drive = the short scripted drive, 0 = none), SPEED (1),
# DEMO_TIMEOUT (wall s the demo mission may take, 3600).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-build}"
case "$build_dir" in /*) ;; *) build_dir="$repo/$build_dir" ;; esac
grpc_port="${GRPC_PORT:-50051}"
http_port="${HTTP_PORT:-8080}"
speed="${SPEED:-1}"
python=/usr/bin/python3

server_bin="${YOUBOT_SERVER:-}"
if [[ -z "$server_bin" ]]; then
  if [[ -x "$build_dir/server/app/youbot-server" ]]; then
    server_bin="$build_dir/server/app/youbot-server"
  else
    server_bin="$(find "$build_dir" -type f -name youbot-server -perm -u+x 2>/dev/null | head -n 1 || true)"
  fi
fi
if [[ -z "$server_bin" || ! -x "$server_bin" ]]; then
  echo "run_demo: youbot-server not found under $build_dir (run 'make build' first)" >&2
  exit 1
fi

args=(--grpc-port "$grpc_port" --http-port "$http_port" --speed "$speed")
if [[ -n "${YOUBOT_TOKEN:-}" ]]; then args+=(--token "$YOUBOT_TOKEN"); fi

log="$(mktemp -t youbot-server.XXXXXX.log)"
server_pid=""

stop_server() {
  trap - EXIT INT TERM
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then
    echo
    echo "run_demo: stopping youbot-server (pid $server_pid)"
    # SIGTERM: a background job of a script ignores SIGINT; the server stops cleanly on both.
    kill -TERM "$server_pid" 2>/dev/null || true
    for _ in $(seq 1 100); do
      kill -0 "$server_pid" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$server_pid" 2>/dev/null; then
      echo "run_demo: server did not stop in 10 s, killing it" >&2
      kill -KILL "$server_pid" 2>/dev/null || true
    fi
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -f "$log"
}
trap stop_server EXIT
trap 'exit 130' INT TERM

shown=(--grpc-port "$grpc_port" --http-port "$http_port" --speed "$speed")
if [[ -n "${YOUBOT_TOKEN:-}" ]]; then shown+=(--token '***'); fi
echo "run_demo: starting $server_bin ${shown[*]}"
"$server_bin" "${args[@]}" > >(tee "$log") 2>&1 &
server_pid=$!

# The server prints both addresses once it listens; then health must say SERVING.
for _ in $(seq 1 600); do
  if ! kill -0 "$server_pid" 2>/dev/null; then
    echo "run_demo: youbot-server exited during start-up (is port $grpc_port or $http_port in use?)" >&2
    exit 1
  fi
  if grep -q "gRPC listening on" "$log" && grep -q "Dashboard: http" "$log"; then break; fi
  sleep 0.1
done
grpc_addr="$(grep -o 'gRPC listening on [0-9.]*:[0-9]*' "$log" | head -n 1 | awk '{print $4}' || true)"
dash_url="$(grep -o 'Dashboard: http[^ ]*' "$log" | head -n 1 | awk '{print $2}' || true)"
grpc_addr="${grpc_addr:-127.0.0.1:$grpc_port}"
dash_url="${dash_url:-http://127.0.0.1:$http_port/}"

export PYTHONPATH="$repo/clients/python${PYTHONPATH:+:$PYTHONPATH}"
if ! "$python" -m youbot_client --target "$grpc_addr" health --wait 60 >/dev/null; then
  echo "run_demo: the server did not become healthy" >&2
  exit 1
fi

cat <<EOF

  youbot is running on the default house.
    Dashboard  $dash_url
    gRPC       $grpc_addr
    CLI        clients/python/youbot --target $grpc_addr state

EOF

demo="${DEMO:-1}"
if [[ "$demo" == "drive" ]]; then
  echo "run_demo: demo drive (clients/python/scenarios/demo_drive.py)"
  "$python" "$repo/clients/python/scenarios/demo_drive.py" --target "$grpc_addr" --no-reset \
    || echo "run_demo: the demo drive did not pass; the server keeps running" >&2
elif [[ "$demo" != "0" ]]; then
  echo "run_demo: demo mission: explore, identify tables, transfer from the easy table"
  echo "run_demo:   (clients/python/scenarios/transfer_default_house.py; watch it on the dashboard)"
  report="$(mktemp -t youbot-demo.XXXXXX.json)"
  if "$python" "$repo/clients/python/scenarios/transfer_default_house.py" --target "$grpc_addr" \
      --timeout "${DEMO_TIMEOUT:-3600}" --report "$report"; then
    echo "run_demo: the demo mission passed"
  else
    echo "run_demo: the demo mission did not pass; the server keeps running" >&2
  fi
  rm -f "$report"
fi

echo
echo "run_demo: server running. Dashboard $dash_url  gRPC $grpc_addr  (Ctrl-C to stop)"
wait "$server_pid" || true
server_pid=""
