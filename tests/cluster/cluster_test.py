#!/usr/bin/env python3
"""scripts/cluster.sh against the real HAProxy and real `uamp serve` processes, on loopback.

Starts three servers (one worker each) behind HAProxy, waits for the JSON-RPC health checks to
bring all three up, sends requests through the balancer from parallel clients (every one answered,
and spread over the servers), kills one server with SIGKILL (the balancer's health check takes it
out within a few seconds, and every request sent after that is answered), then stops
the cluster (no process left). Also: bad options are refused with exit status 2.

Usage: cluster_test.py UAMP_EXECUTABLE SOURCE_DIR
"""

import concurrent.futures
import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import tempfile
import time

TIMEOUT_S = 60


def free_ports(count):
    """A base port with `count` consecutive free loopback ports."""
    for _ in range(200):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            base = probe.getsockname()[1]
        if base + count >= 65535:
            continue
        sockets = []
        try:
            for port in range(base, base + count):
                s = socket.socket()
                s.bind(("127.0.0.1", port))
                sockets.append(s)
            return base
        except OSError:
            continue
        finally:
            for s in sockets:
                s.close()
    raise RuntimeError("no run of free loopback ports")


def call(port, method, params=None, request_id=1):
    with socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S) as s:
        f = s.makefile("rw", encoding="utf-8", newline="\n")
        request = {"jsonrpc": "2.0", "id": request_id, "method": method}
        if params is not None:
            request["params"] = params
        f.write(json.dumps(request) + "\n")
        f.flush()
        line = f.readline()
        if not line:
            raise ConnectionError(f"the connection closed without an answer to {method}")
        return json.loads(line)


def stat_rows(sock_path):
    """HAProxy's `show stat` over its stats socket: one dict per proxy or server row."""
    with socket.socket(socket.AF_UNIX) as s:
        s.connect(str(sock_path))
        s.sendall(b"show stat\n")
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    lines = data.decode().splitlines()
    header = lines[0].lstrip("# ").split(",")
    return [dict(zip(header, fields)) for fields in (line.split(",") for line in lines[1:])
            if len(fields) >= len(header)]


def server_states(sock_path):
    """HAProxy's view of the backend's servers: name -> status ("UP", "DOWN", ...)."""
    return {row["svname"]: row["status"].split(" ")[0] for row in stat_rows(sock_path)
            if row["pxname"] == "uamp_servers" and row["svname"].startswith("uamp")}


def process_gone(pid):
    try:
        with open(f"/proc/{pid}/status") as status:
            return any(line.startswith("State:") and "Z" in line.split()[1] for line in status)
    except FileNotFoundError:
        return True


def wait_for(predicate, what, timeout_s=15.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


# A plan that searches for a long time (a goal inside a closed cage): holds a server's one worker.
CAGE = {"format": "uamp.task/1", "name": "cage", "start": {"base": {"xyz": [0, 0, 1.0]}},
        "scene": [{"name": "floor", "box": {"size": [8, 8, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}}]
        + [{"name": f"wall{i}", "box": {"size": size}, "pose": {"xyz": xyz}} for i, (size, xyz) in
           enumerate([([1.6, 1.6, 0.05], [2.5, 0, 0.2]), ([1.6, 1.6, 0.05], [2.5, 0, 1.8]),
                      ([1.6, 0.05, 1.6], [2.5, 0.8, 1.0]), ([1.6, 0.05, 1.6], [2.5, -0.8, 1.0]),
                      ([0.05, 1.6, 1.6], [1.7, 0, 1.0]), ([0.05, 1.6, 1.6], [3.3, 0, 1.0])])],
        "steps": [{"action": "goto", "base": {"xyz": [2.5, 0, 1.0]}}],
        "planner": {"sampling_time_s": 60}}


def backend_queue(sock_path):
    """Connections waiting in HAProxy's queue of the backend (its BACKEND row's qcur)."""
    for row in stat_rows(sock_path):
        if row["pxname"] == "uamp_servers" and row["svname"] == "BACKEND":
            return int(row["qcur"] or 0)
    return 0


def check_busy_answers(uamp, source, script, check):
    """One server, one worker, --max-queue 1: a connection beyond the queue and one while no
    server is up are answered -32002 with their ids, not queued or dropped without a word."""
    with tempfile.TemporaryDirectory(prefix="uamp_cluster_busy_") as tmp:
        folder = pathlib.Path(tmp)
        port = free_ports(2)
        start = subprocess.run(
            ["bash", str(script), "start", "--servers", "1", "--workers", "1", "--max-queue", "1",
             "--port", str(port), "--dir", str(folder), "--uamp", uamp],
            capture_output=True, text=True, cwd=source)
        check(start.returncode == 0, f"a one-server cluster starts ({start.stderr.strip()})")
        if start.returncode != 0:
            return
        try:
            sock = folder / "haproxy.sock"
            wait_for(lambda: sock.exists() and server_states(sock).get("uamp1") == "UP", "uamp1 UP")
            holder = socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S)
            holder.sendall((json.dumps({"jsonrpc": "2.0", "id": "hold", "method": "plan",
                                        "params": {"task": CAGE}}) + "\n").encode())
            wait_for(lambda: call(port + 1, "server.info")["result"]["load"]["running"] == 1,
                     "the server's worker to be busy")
            waiting = socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S)
            waiting.sendall(b'{"jsonrpc":"2.0","id":"w","method":"ping"}\n')
            wait_for(lambda: backend_queue(sock) == 1, "one connection in HAProxy's queue")
            answer = call(port, "ping", None, "beyond")
            check(answer.get("id") == "beyond" and answer.get("error", {}).get("code") == -32002
                  and "queue" in answer["error"]["message"],
                  f"a connection beyond --max-queue is answered -32002 at once: {answer}")
            holder.close()  # the server cancels the abandoned plan; the queued ping gets its turn
            line = waiting.makefile("r").readline()
            check('"pong":true' in line, f"the queued connection is then served: {line.strip()}")
            waiting.close()
            os.kill(int((folder / "server-1.pid").read_text()), signal.SIGKILL)
            wait_for(lambda: server_states(sock).get("uamp1") == "DOWN", "uamp1 DOWN", 10.0)
            answer = call(port, "plan", {"task": CAGE}, 7)
            check(answer.get("id") == 7 and answer.get("error", {}).get("code") == -32002
                  and "no uamp server is up" in answer["error"]["message"],
                  f"with no server up a request is answered -32002: {answer}")
        finally:
            subprocess.run(["bash", str(script), "stop", "--dir", str(folder)],
                           capture_output=True, text=True, cwd=source)


def main():
    uamp, source = sys.argv[1], pathlib.Path(sys.argv[2])
    script = source / "scripts" / "cluster.sh"
    failures = []

    def check(condition, message):
        print(("ok    " if condition else "FAIL  ") + message, flush=True)
        if not condition:
            failures.append(message)

    # Bad options: exit 2 and a message, nothing started.
    for bad in (["--servers", "0"], ["--workers", "x"], ["--port", "70000"], ["--frobnicate"]):
        run = subprocess.run(["bash", str(script), "start", *bad], capture_output=True, text=True)
        check(run.returncode == 2 and "cluster.sh:" in run.stderr,
              f"start {' '.join(bad)} is refused with exit 2 ({run.stderr.strip()})")

    task = json.loads((source / "examples" / "cabinet.json").read_text())
    with tempfile.TemporaryDirectory(prefix="uamp_cluster_") as tmp:
        folder = pathlib.Path(tmp)
        port = free_ports(4)
        start = subprocess.run(
            ["bash", str(script), "start", "--servers", "3", "--workers", "1", "--port", str(port),
             "--dir", str(folder), "--uamp", uamp],
            capture_output=True, text=True, cwd=source)
        check(start.returncode == 0, f"the cluster starts ({start.stdout.strip()} {start.stderr.strip()})")
        if start.returncode != 0:
            return 1
        try:
            config = (folder / "haproxy.cfg").read_text()
            check("balance leastconn" in config and config.count("maxconn 1") == 1,
                  "the configuration balances by least connections with maxconn = workers")
            sock = folder / "haproxy.sock"
            wait_for(lambda: sock.exists(), "HAProxy's stats socket")
            states = wait_for(lambda: (lambda s: s if len(s) == 3 and all(v == "UP" for v in s.values()) else None)(
                server_states(sock)), "three servers UP")
            check(True, f"HAProxy's health checks (JSON-RPC ping) bring all servers up: {states}")

            # Parallel clients through the balancer: every request answered, spread over servers.
            with concurrent.futures.ThreadPoolExecutor(max_workers=6) as pool:
                answers = list(pool.map(
                    lambda i: call(port, "task.validate", {"task": task}, i), range(12)))
            check(all(a.get("result", {}).get("valid") is True for a in answers),
                  f"12 task.validate requests through HAProxy, all answered valid")
            served = [sum("task.validate" in line for line in
                          (folder / f"server-{i}.log").read_text().splitlines()) for i in (1, 2, 3)]
            check(sum(served) == 12 and sum(1 for n in served if n > 0) >= 2,
                  f"the requests were spread over the servers: {served}")

            # A server killed with SIGKILL: taken out by the health check; requests still answered.
            victim = int((folder / "server-2.pid").read_text())
            os.kill(victim, signal.SIGKILL)
            killed_at = time.monotonic()
            # SIGKILL is delivered asynchronously: until the process is gone its listening socket
            # may still complete a handshake, and that connection then drops mid-request (which
            # only a client's retry can recover). The balancer's part starts once it is gone.
            wait_for(lambda: process_gone(victim), "the killed server to be gone", 5.0)
            # HAProxy takes it out by its health checks (2 failures 1 s apart) or at its first
            # refused connection; a connection made in between may end unanswered (a client's
            # retry is the remedy), so the balancer's promise starts once it is DOWN.
            wait_for(lambda: server_states(sock).get("uamp2") == "DOWN", "uamp2 DOWN", 10.0)
            check(True, f"the killed server is marked DOWN after {time.monotonic() - killed_at:.1f} s")
            answers = [call(port, "ping", None, 100 + i) for i in range(9)]
            check(all(a.get("result", {}).get("pong") is True for a in answers),
                  "9 pings after that, all answered")
            with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
                answers = list(pool.map(
                    lambda i: call(port, "task.validate", {"task": task}, 200 + i), range(8)))
            check(all(a.get("result", {}).get("valid") is True for a in answers),
                  "8 task.validate requests with one server down, all answered")
        finally:
            stop = subprocess.run(["bash", str(script), "stop", "--dir", str(folder)],
                                  capture_output=True, text=True, cwd=source)
            check(stop.returncode == 0, f"the cluster stops ({stop.stdout.strip()})")
            left = [p.name for p in folder.glob("*.pid")]
            check(not left, f"no pid file left ({left})")
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                check(False, "the balancer's port is closed after stop")
            except OSError:
                check(True, "the balancer's port is closed after stop")

    check_busy_answers(uamp, source, script, check)

    print(f"{len(failures)} failed" if failures else "cluster test: every check passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
