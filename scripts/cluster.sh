#!/usr/bin/env bash
# A fleet of `uamp serve` processes behind HAProxy (Debian's haproxy, TCP mode) on this machine.
#
#   bash scripts/cluster.sh start  [options]   write DIR/haproxy.cfg, start the servers and HAProxy
#   bash scripts/cluster.sh stop   [--dir DIR] stop HAProxy and the servers started in DIR
#   bash scripts/cluster.sh status [--dir DIR] which processes of DIR run, and HAProxy's view of them
#   bash scripts/cluster.sh config [options]   print the HAProxy configuration only
#
# Options (defaults in brackets):
#   --servers N           uamp serve processes [2]
#   --workers W           worker threads of each; also each server's HAProxy maxconn [1]
#   --port P              the balancer's port, where clients connect [7700]
#   --host H              the balancer's address [127.0.0.1]
#   --base-port B         the servers listen on 127.0.0.1:B, B+1, ... [P+1]
#   --max-queue Q         connections that may wait in HAProxy for a free server; one more is
#                         answered JSON-RPC -32002 (busy) at once, as is every connection while no
#                         server is up [256]
#   --queue-timeout-s S   a connection that waits longer than S for a free server is closed by
#                         HAProxy (TCP mode cannot answer it; the client sees the connection end,
#                         never a hang) [30]
#   --dir DIR             configuration, pid files and logs [out/cluster]
#   --uamp PATH           the uamp executable [build/bin/uamp]
#   --backend HOST:PORT   (config only, repeatable) a server on another machine, instead of the
#                         local ones: the same configuration fronts servers on several machines
#   -- ARGS...            passed on to every `uamp serve` (e.g. --models DIR, --timeout-s S)
#
# Balancing: `leastconn`, each server's `maxconn` equal to its workers (more connections queue in
# HAProxy, not in a busy server); a health check every second that sends a JSON-RPC `ping` and
# expects `"pong":true` (two failures take a server out, one success brings it back); a refused
# connection marks its server down at once and is re-dispatched to another one.
set -euo pipefail
cd "$(dirname "$0")/.."

command="${1:-}"
if [ -z "$command" ] || [ "$command" = "--help" ] || [ "$command" = "-h" ]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  [ -z "$command" ] && exit 2 || exit 0
fi
shift

servers=2 workers=1 port=7700 host=127.0.0.1 base_port="" queue_timeout_s=30 max_queue=256
dir=out/cluster uamp=build/bin/uamp
backends=() serve_args=()
die() { echo "cluster.sh: $*" >&2; exit 2; }
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }
while (($#)); do
  case "$1" in
    --servers) servers="${2:?--servers needs a number}"; shift 2 ;;
    --workers) workers="${2:?--workers needs a number}"; shift 2 ;;
    --port) port="${2:?--port needs a number}"; shift 2 ;;
    --host) host="${2:?--host needs an address}"; shift 2 ;;
    --base-port) base_port="${2:?--base-port needs a number}"; shift 2 ;;
    --max-queue) max_queue="${2:?--max-queue needs a number}"; shift 2 ;;
    --queue-timeout-s) queue_timeout_s="${2:?--queue-timeout-s needs a number}"; shift 2 ;;
    --dir) dir="${2:?--dir needs a folder}"; shift 2 ;;
    --uamp) uamp="${2:?--uamp needs a path}"; shift 2 ;;
    --backend) backends+=("${2:?--backend needs HOST:PORT}"); shift 2 ;;
    --) shift; serve_args=("$@"); break ;;
    *) die "unknown option '$1' (see: bash scripts/cluster.sh --help)" ;;
  esac
done
is_uint "$servers" && ((servers >= 1 && servers <= 64)) || die "--servers must be 1..64, not '$servers'"
is_uint "$workers" && ((workers >= 1 && workers <= 256)) || die "--workers must be 1..256, not '$workers'"
is_uint "$port" && ((port >= 1 && port <= 65535)) || die "--port must be 1..65535, not '$port'"
[ -n "$base_port" ] || base_port=$((port + 1))
is_uint "$base_port" && ((base_port >= 1 && base_port + servers - 1 <= 65535)) ||
  die "--base-port must leave room for $servers ports below 65536, not '$base_port'"
is_uint "$max_queue" && ((max_queue <= 100000)) || die "--max-queue must be 0..100000, not '$max_queue'"
is_uint "$queue_timeout_s" && ((queue_timeout_s >= 1)) || die "--queue-timeout-s must be a whole number of seconds >= 1"

if ((${#backends[@]} == 0)); then
  for ((i = 0; i < servers; ++i)); do backends+=("127.0.0.1:$((base_port + i))"); done
fi

# The health check's request and the answer it expects. HAProxy sends the request as hex bytes
# (send-binary), so that its newline needs no escaping.
ping='{"jsonrpc":"2.0","id":"haproxy-health","method":"ping"}'
ping_hex=$(printf '%s\n' "$ping" | od -An -v -tx1 | tr -d ' \n')

write_config() {
  cat <<EOF
# Written by scripts/cluster.sh: HAProxy in TCP mode in front of uamp serve (JSON-RPC over TCP).
global
    maxconn 4096
    stats socket $(realpath -m "$dir")/haproxy.sock mode 600 level admin
    # JSON-RPC answers for the connections that cannot be placed (scripts/cluster/busy.lua).
    setenv UAMP_MAX_QUEUE ${max_queue}
    lua-load $(realpath "scripts/cluster/busy.lua")

defaults
    mode tcp
    timeout connect 2s
    # A plan may take minutes: a connection's idle time is bounded by the servers' own timeouts.
    timeout client 1h
    timeout server 1h
    timeout queue ${queue_timeout_s}s
    # A connection that could not be set up is retried on another server (redispatch on every
    # retry), so a server that died between two health checks loses no new connection.
    option redispatch 1
    retries 3

frontend uamp
    bind ${host}:${port}
    # Answered -32002 at once rather than queued without end or refused without a word.
    tcp-request content use-service lua.uamp_no_server if { nbsrv(uamp_servers) eq 0 }
    tcp-request content use-service lua.uamp_queue_full if { queue(uamp_servers) ge ${max_queue} }
    default_backend uamp_servers

backend uamp_servers
    balance leastconn
    option tcp-check
    tcp-check connect
    tcp-check send-binary ${ping_hex}
    tcp-check expect rstring "pong\"[[:space:]]*:[[:space:]]*true"
    # A refused or failed connection marks its server down at once (observe layer4), before the
    # next health check: a server that died takes no more connections.
    default-server check inter 1s fall 2 rise 1 maxconn ${workers} observe layer4 error-limit 1 on-error mark-down
EOF
  local i=0
  for backend in "${backends[@]}"; do
    i=$((i + 1))
    echo "    server uamp$i $backend"
  done
}

pid_alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

stop_all() {
  local stopped=0
  for pid_file in "$dir"/haproxy.pid "$dir"/server-*.pid; do
    [ -f "$pid_file" ] || continue
    if pid_alive "$pid_file"; then
      kill "$(cat "$pid_file")" 2>/dev/null || true
      stopped=$((stopped + 1))
    fi
  done
  # Wait for them to end (SIGTERM: the servers finish or cancel their work, then exit).
  for _ in $(seq 1 100); do
    local running=0
    for pid_file in "$dir"/haproxy.pid "$dir"/server-*.pid; do
      [ -f "$pid_file" ] && pid_alive "$pid_file" && running=1
    done
    ((running)) || break
    sleep 0.1
  done
  for pid_file in "$dir"/haproxy.pid "$dir"/server-*.pid; do
    [ -f "$pid_file" ] || continue
    pid_alive "$pid_file" && kill -9 "$(cat "$pid_file")" 2>/dev/null || true
    rm -f "$pid_file"
  done
  echo "cluster.sh: stopped $stopped process(es) of $dir"
}

case "$command" in
  config)
    write_config
    ;;
  start)
    command -v haproxy >/dev/null || die "haproxy is not installed (bash scripts/setup.sh installs it)"
    [ -x "$uamp" ] || die "no uamp executable at $uamp (build it first: bash scripts/setup.sh)"
    mkdir -p "$dir"
    for pid_file in "$dir"/haproxy.pid "$dir"/server-*.pid; do
      pid_alive "$pid_file" && die "a cluster already runs in $dir (bash scripts/cluster.sh stop --dir $dir)"
    done
    write_config > "$dir/haproxy.cfg.tmp"
    haproxy -c -q -f "$dir/haproxy.cfg.tmp" || die "HAProxy rejects the configuration $dir/haproxy.cfg.tmp"
    mv "$dir/haproxy.cfg.tmp" "$dir/haproxy.cfg"
    for ((i = 0; i < servers; ++i)); do
      "$uamp" serve --host 127.0.0.1 --port $((base_port + i)) --workers "$workers" "${serve_args[@]}" \
        > "$dir/server-$((i + 1)).log" 2>&1 < /dev/null &
      echo $! > "$dir/server-$((i + 1)).pid"
    done
    # Each server must be listening before HAProxy's first health check.
    for ((i = 0; i < servers; ++i)); do
      ok=0
      for _ in $(seq 1 100); do
        if (exec 3<> "/dev/tcp/127.0.0.1/$((base_port + i))") 2>/dev/null; then ok=1; break; fi
        pid_alive "$dir/server-$((i + 1)).pid" || break
        sleep 0.1
      done
      if ((!ok)); then
        echo "cluster.sh: server $((i + 1)) did not start on port $((base_port + i)):" >&2
        tail -5 "$dir/server-$((i + 1)).log" >&2 || true
        stop_all >&2
        exit 1
      fi
    done
    haproxy -D -f "$dir/haproxy.cfg" -p "$dir/haproxy.pid" || { stop_all >&2; die "HAProxy did not start"; }
    echo "cluster.sh: $servers server(s) x $workers worker(s) behind HAProxy on $host:$port ($dir)"
    ;;
  stop)
    stop_all
    ;;
  status)
    for pid_file in "$dir"/haproxy.pid "$dir"/server-*.pid; do
      [ -f "$pid_file" ] || continue
      name=$(basename "$pid_file" .pid)
      if pid_alive "$pid_file"; then echo "$name: running (pid $(cat "$pid_file"))"; else echo "$name: not running"; fi
    done
    if [ -S "$dir/haproxy.sock" ] && command -v socat >/dev/null; then
      echo "show stat" | socat stdio "unix-connect:$dir/haproxy.sock" | cut -d, -f1,2,18 | grep uamp
    fi
    ;;
  *)
    die "unknown command '$command' (start, stop, status, config)"
    ;;
esac
