#!/usr/bin/env python3
"""The fleet's figures: throughput from one to two `uamp serve` processes behind HAProxy, and the
latency HAProxy adds to a request.

Starts real clusters with scripts/cluster.sh (Debian's HAProxy, TCP mode, one worker per server) on
loopback and measures, alternating the layouts so that the machine's load hits both alike:
  - throughput: PLANS plan requests (the cabinet task, planner seeds 1..PLANS) from CLIENTS parallel
    clients through the balancer, one connection per request (as a batch client would), for 1 and
    for 2 servers; plans per second and the ratio;
  - latency: PINGS pings on one kept-open connection, straight to a server and through HAProxy;
    and PINGS connect + ping + close, both ways (HAProxy's cost per new connection). p50 and p99;
  - hang-up: HANGUPS clients that send a cabinet `plan` or `plan_and_simulate` straight to a
    one-worker server and hang up after a random 0.02-3 s: how long the work took to stop after
    each hang-up (from the server's log: "stopped S s after the cancel").
Prints Markdown tables (bench/RESULTS.md, "Fleet").

Usage: cluster_benchmark.py [--uamp build/bin/uamp] [--rounds 3] [--plans 12] [--clients 4]
                            [--pings 2000] [--hangups 30]
"""

import argparse
import concurrent.futures
import json
import os
import pathlib
import socket
import statistics
import subprocess
import sys
import tempfile
import time

SOURCE = pathlib.Path(__file__).resolve().parents[2]


def free_base_port(count):
    for _ in range(200):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            base = probe.getsockname()[1]
        if base + count >= 65535:
            continue
        try:
            held = []
            for port in range(base, base + count):
                s = socket.socket()
                held.append(s)
                s.bind(("127.0.0.1", port))
            return base
        except OSError:
            continue
        finally:
            for s in held:
                s.close()
    raise RuntimeError("no run of free loopback ports")


class Cluster:
    """scripts/cluster.sh start/stop around a `with` block."""

    def __init__(self, uamp, servers, folder):
        self.port = free_base_port(servers + 1)
        self.servers = servers
        self.dir = folder
        self.uamp = uamp

    def _script(self, *args):
        subprocess.run(["bash", str(SOURCE / "scripts" / "cluster.sh"), *args],
                       check=True, cwd=SOURCE, stdout=subprocess.DEVNULL)

    def __enter__(self):
        self._script("start", "--servers", str(self.servers), "--workers", "1",
                     "--port", str(self.port), "--dir", str(self.dir), "--uamp", self.uamp)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # every server up in HAProxy's view
            try:
                if ping_once(self.port)["result"]["pong"]:
                    break
            except OSError:
                time.sleep(0.2)
        return self

    def __exit__(self, *exc):
        self._script("stop", "--dir", str(self.dir))


def rpc(stream, method, params=None, request_id=1):
    request = {"jsonrpc": "2.0", "id": request_id, "method": method}
    if params is not None:
        request["params"] = params
    stream.write(json.dumps(request) + "\n")
    stream.flush()
    line = stream.readline()
    if not line:
        raise ConnectionError("closed without an answer")
    return json.loads(line)


def ping_once(port):
    with socket.create_connection(("127.0.0.1", port), timeout=60) as s:
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        return rpc(s.makefile("rw", encoding="utf-8", newline="\n"), "ping")


def quantile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def ping_latencies(port, count, new_connection):
    """Round trips [ms] of `count` pings, on one connection or each on a new one."""
    times = []
    if new_connection:
        for _ in range(count):
            t = time.perf_counter()
            ping_once(port)
            times.append((time.perf_counter() - t) * 1e3)
        return times
    with socket.create_connection(("127.0.0.1", port), timeout=60) as s:
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        stream = s.makefile("rw", encoding="utf-8", newline="\n")
        for i in range(count):
            t = time.perf_counter()
            rpc(stream, "ping", request_id=i)
            times.append((time.perf_counter() - t) * 1e3)
    return times


def plan_one(port, task):
    with socket.create_connection(("127.0.0.1", port), timeout=600) as s:
        answer = rpc(s.makefile("rw", encoding="utf-8", newline="\n"), "plan", {"task": task})
    if "result" not in answer:
        raise RuntimeError(f"plan failed: {answer}")
    return answer["result"]["status"]


def throughput(port, tasks, clients):
    t = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(clients) as pool:
        statuses = list(pool.map(lambda task: plan_one(port, task), tasks))
    return len(statuses) / (time.perf_counter() - t), statuses


def hangup_stop_delays(uamp, cabinet, count):
    """Seconds from each hang-up to the end of the abandoned work, and how many finished first."""
    import random
    import re
    log = tempfile.TemporaryFile(mode="w+")
    server = subprocess.Popen([uamp, "serve", "--port", "0", "--workers", "1"],
                              stdout=subprocess.PIPE, stderr=log, text=True)
    try:
        port = int(server.stdout.readline().rsplit(":", 1)[1])
        rng = random.Random(1)
        for i in range(count):
            method = "plan_and_simulate" if i % 2 else "plan"
            with socket.create_connection(("127.0.0.1", port)) as s:
                s.sendall((json.dumps({"jsonrpc": "2.0", "id": i, "method": method,
                                       "params": {"task": cabinet}}) + "\n").encode())
                time.sleep(rng.uniform(0.02, 3.0 if i % 2 else 0.8))
            time.sleep(0.3)
    finally:
        server.terminate()
        server.wait(timeout=30)
    log.seek(0)
    text = log.read()
    delays = [float(x) for x in re.findall(r"stopped ([0-9.]+)s after the cancel", text)]
    return delays, text.count(" ok")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--uamp", default=str(SOURCE / "build" / "bin" / "uamp"))
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--plans", type=int, default=12)
    parser.add_argument("--clients", type=int, default=4)
    parser.add_argument("--pings", type=int, default=2000)
    parser.add_argument("--hangups", type=int, default=30)
    args = parser.parse_args()
    cabinet = json.loads((SOURCE / "examples" / "cabinet.json").read_text())
    tasks = []
    for seed in range(1, args.plans + 1):
        task = json.loads(json.dumps(cabinet))
        task.setdefault("planner", {})["seed"] = seed
        tasks.append(task)

    rates = {1: [], 2: []}
    latency = {}
    statuses = {}
    with tempfile.TemporaryDirectory(prefix="uamp_cluster_bench_") as folder:
        for r in range(args.rounds):
            for servers in (1, 2) if r % 2 == 0 else (2, 1):
                with Cluster(args.uamp, servers, pathlib.Path(folder) / f"c{r}_{servers}") as c:
                    rate, statuses[servers] = throughput(c.port, tasks, args.clients)
                    rates[servers].append(rate)
                    print(f"round {r}: {servers} server(s): {rate:.2f} plans/s", file=sys.stderr)
                    if servers == 1:
                        for kept in (True, False):
                            for name, port in (("direct", c.port + 1), ("haproxy", c.port)):
                                key = (name, kept)
                                latency.setdefault(key, []).extend(
                                    ping_latencies(port, args.pings, new_connection=not kept))
    if statuses[1] != statuses[2]:
        print("warning: the plans' statuses differ between the layouts", file=sys.stderr)
    one, two = statistics.median(rates[1]), statistics.median(rates[2])
    ratios = [b / a for a, b in zip(rates[1], rates[2])]
    print(f"Throughput, {args.plans} cabinet plans from {args.clients} clients, "
          f"{args.rounds} rounds (medians):\n")
    print("| servers (1 worker each) | plans/s per round | median |")
    print("|---|---|---|")
    for n in (1, 2):
        print(f"| {n} | {' / '.join(f'{x:.2f}' for x in rates[n])} | {statistics.median(rates[n]):.2f} |")
    print(f"\nratio 2/1: {two / one:.2f} (per round: {' / '.join(f'{x:.2f}' for x in ratios)})\n")
    print(f"Ping round trips, {args.pings} × {args.rounds} rounds each [ms]:\n")
    print("| path | connection | p50 | p99 |")
    print("|---|---|---|---|")
    for kept in (True, False):
        for name in ("direct", "haproxy"):
            values = latency[(name, kept)]
            print(f"| {name} | {'kept open' if kept else 'new per ping'} | "
                  f"{quantile(values, 0.5):.3f} | {quantile(values, 0.99):.3f} |")
    for kept in (True, False):
        added50 = quantile(latency[("haproxy", kept)], 0.5) - quantile(latency[("direct", kept)], 0.5)
        added99 = quantile(latency[("haproxy", kept)], 0.99) - quantile(latency[("direct", kept)], 0.99)
        print(f"\nadded by HAProxy ({'kept open' if kept else 'new per ping'}): "
              f"p50 {added50:+.3f} ms, p99 {added99:+.3f} ms")
    if args.hangups > 0:
        delays, finished = hangup_stop_delays(args.uamp, cabinet, args.hangups)
        print(f"\nHang-up: {len(delays)} of {args.hangups} clients hung up while their work ran "
              f"({finished} finished first); the work stopped after: median "
              f"{statistics.median(delays) * 1e3:.1f} ms, max {max(delays) * 1e3:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
