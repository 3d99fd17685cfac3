#!/usr/bin/env python3
"""`uamp bench --endpoint` through the real HAProxy (scripts/cluster.sh) and `--shard`/`merge`.

Runs a small deterministic suite (RRTConnect and KPIECE1 with OMPL's simplifier: planners that stop
at their first solution) locally, then through HAProxy in front of three `uamp serve` processes (one
worker each) while one server is killed with SIGKILL mid-suite, then as three shards merged with
`uamp bench merge`. Every output file (OMPL logs, summary.json, summary.md, the plots but time.svg)
must equal the local run's once the timing fields are masked (TIMING_* below: wall and CPU times,
peak memory, real-time factor, and where and when: host, CPU, date). Also: bad --endpoint, --shard
and merge inputs exit 2 with a sentence naming the problem.

Usage: bench_fleet_test.py UAMP_EXECUTABLE SOURCE_DIR
"""

import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from cluster_test import free_ports, process_gone, server_states, wait_for  # noqa: E402

SUITE = ["--suite", "paper", "--samplers", "RRTConnect,KPIECE1", "--refinements", "simplifier",
         "--models", "vkc", "--runs", "6", "--max-problems", "6", "--task-runs", "0",
         "--time", "0.3", "--seed", "7"]

# summary.json: keys whose values are timings (or where and when the suite ran).
TIMING_KEYS = {"host", "cpu", "date", "memory_mb", "real_time_factor", "median_real_time_factor",
               "time", "cpu_time"}
# OMPL logs: run properties that are timings.
TIMING_PROPERTIES = {"time REAL", "cpu time REAL", "memory REAL", "sampling time REAL",
                     "optimization time REAL"}
# summary.md: table columns whose header names a time (or CPU time, a real-time factor, or is in
# ms); in the per-problem table ("success, median time [ms]") the part of each cell after the comma.
TIMING_COLUMN = re.compile(r"time|CPU|real-time|\[ms\]", re.IGNORECASE)


def is_timing_key(key):
    return key in TIMING_KEYS or (key.endswith("time_s") and key != "sampling_time_budget_s")


def mask_json(value):
    if isinstance(value, dict):
        return {k: ("<timing>" if is_timing_key(k) else mask_json(v)) for k, v in value.items()}
    if isinstance(value, list):
        return [mask_json(v) for v in value]
    return value


def mask_log(text):
    lines = text.splitlines()
    out, properties, in_cpu_block, after_command = [], [], False, False
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("Running on ") or line.startswith("Starting at "):
            out.append(line.split(" at ")[0] if line.startswith("Starting") else "Running on <host>")
        elif line.endswith("seconds spent to collect the data"):
            out.append("<timing> seconds spent to collect the data")
        elif re.fullmatch(r"\d+ (properties|common properties) for each run", line):
            count = int(line.split()[0])
            out.append(line)
            properties = lines[i + 1:i + 1 + count]
            out.extend(properties)
            i += count
        elif properties and line.count(";") >= len(properties) - 1 and ";" in line:
            values = [v.strip() for v in line.split(";")]
            masked = ["<timing>" if j < len(properties) and properties[j] in TIMING_PROPERTIES
                      else v for j, v in enumerate(values)]
            out.append("; ".join(masked))
        else:
            out.append(line)
        i += 1
    # The CPU block (<<<| model |>>> after the command's block) names the machine.
    text = "\n".join(out)
    blocks = text.split("<<<|")
    if len(blocks) >= 3:
        blocks[2] = "\n<cpu>\n|>>>" + blocks[2].split("|>>>", 1)[1]
    return "<<<|".join(blocks)


def mask_markdown(text):
    out, timing_columns, per_problem = [], set(), False
    for line in text.splitlines():
        if line.startswith("## "):
            per_problem = "median time" in line
        if per_problem and line.startswith("|") and "%," in line:
            cells = line.strip().strip("|").split("|")
            out.append("|".join([cells[0]] + [c.split(",")[0] + ", <timing>" for c in cells[1:]]))
            continue
        if line.startswith("- host:"):
            out.append("- host: <masked>")
            continue
        if line.startswith("|"):
            cells = line.strip().strip("|").split("|")
            if not re.fullmatch(r"[-| :]+", line):
                if all(not re.search(r"\d", c) or TIMING_COLUMN.search(c) for c in cells[:1]) and \
                        any(TIMING_COLUMN.search(c) for c in cells):
                    timing_columns = {j for j, c in enumerate(cells) if TIMING_COLUMN.search(c)}
                    out.append(line)
                    continue
                cells = ["<timing>" if j in timing_columns else c for j, c in enumerate(cells)]
                out.append("|" + "|".join(cells) + "|")
                continue
        elif not line.strip():
            timing_columns = set()
        out.append(line)
    return "\n".join(out)


def masked_outputs(folder):
    """relative path -> masked text, for every result file of a suite folder."""
    files = {}
    for path in sorted(folder.rglob("*")):
        if not path.is_file():
            continue
        rel = str(path.relative_to(folder))
        text = path.read_text()
        if rel == "summary.json":
            files[rel] = json.dumps(mask_json(json.loads(text)), indent=1)
        elif rel.startswith("logs/"):
            files[rel] = mask_log(text)
        elif rel == "summary.md":
            files[rel] = mask_markdown(text)
        elif rel == "plots/time.svg":
            files[rel] = "<a chart of timings>"
        else:
            files[rel] = text
    return files


def first_difference(a, b):
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            return f"{name} only in {'the first' if name in a else 'the second'}"
        if a[name] != b[name]:
            for n, (x, y) in enumerate(zip(a[name].splitlines(), b[name].splitlines())):
                if x != y:
                    return f"{name} line {n + 1}:\n    {x}\n    {y}"
            return f"{name}: one is longer"
    return None


def main():
    uamp, source = sys.argv[1], pathlib.Path(sys.argv[2])
    script = source / "scripts" / "cluster.sh"
    failures = []

    def check(condition, message):
        print(("ok    " if condition else "FAIL  ") + message, flush=True)
        if not condition:
            failures.append(message)

    def bench(*args, cwd):
        return subprocess.run([uamp, "bench", *args], capture_output=True, text=True, cwd=cwd)

    with tempfile.TemporaryDirectory(prefix="uamp_bench_fleet_") as tmp:
        folder = pathlib.Path(tmp)
        port = free_ports(4)

        # Bad options: exit 2 with a sentence naming the problem.
        for args, expected in (
                (["--endpoint", f"127.0.0.1:{port}"], "cannot reach a uamp server at"),
                (["--endpoint", "nowhere"], "expected HOST:PORT"),
                (["--shard", "0/3"], "K must be between 1 and N (3)"),
                (["--shard", "4/3"], "K must be between 1 and N (3)"),
                (["--shard", "two/3"], "expected K/N"),
                (["--shard", "1/0"], "N must be at least 1")):
            run = bench(*SUITE, *args, "--out", str(folder / "bad"), cwd=folder)
            check(run.returncode == 2 and expected in run.stderr,
                  f"bench {' '.join(args)} exits 2: {run.stderr.strip()}")

        started = time.monotonic()
        local = bench(*SUITE, "--jobs", "2", "--out", str(folder / "local"), cwd=folder)
        local_s = time.monotonic() - started
        check(local.returncode == 0, f"the local suite runs ({local_s:.1f} s) {local.stderr[-300:]}")
        expected = masked_outputs(folder / "local")
        summary = json.loads((folder / "local" / "summary.json").read_text())
        check(len(expected) >= 6 and "median_length" in json.dumps(summary),
              f"the local run wrote {len(expected)} files")
        # The masks keep the results: another seed's results differ from these.
        other = dict(expected)
        other["summary.json"] = expected["summary.json"].replace('"seed": 7', '"seed": 8')
        check(first_difference(expected, other) is not None, "the comparison sees a difference")

        cluster = folder / "cluster"
        start = subprocess.run(
            ["bash", str(script), "start", "--servers", "3", "--workers", "1", "--port", str(port),
             "--dir", str(cluster), "--uamp", uamp],
            capture_output=True, text=True, cwd=source)
        check(start.returncode == 0, f"the cluster starts {start.stderr.strip()}")
        if start.returncode != 0:
            return 1
        try:
            sock = cluster / "haproxy.sock"
            wait_for(lambda: sock.exists(), "HAProxy's stats socket")
            wait_for(lambda: (lambda s: len(s) == 3 and all(v == "UP" for v in s.values()))(
                server_states(sock)), "three servers UP")

            def served(i):
                log = cluster / f"server-{i}.log"
                return sum("bench.run" in line for line in log.read_text().splitlines())

            started = time.monotonic()
            remote = subprocess.Popen(
                [uamp, "bench", *SUITE, "--jobs", "3", "--endpoint", f"127.0.0.1:{port}",
                 "--out", str(folder / "remote")],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=folder)
            # Mid-suite: once server 2 has started answering runs.
            wait_for(lambda: served(2) >= 1 or remote.poll() is not None, "server 2 to serve a run",
                     60.0)
            victim = int((cluster / "server-2.pid").read_text())
            killed_after = served(2)
            mid_suite = remote.poll() is None
            os.kill(victim, signal.SIGKILL)
            wait_for(lambda: process_gone(victim), "the killed server to be gone", 5.0)
            out, err = remote.communicate(timeout=240)
            remote_s = time.monotonic() - started
            check(mid_suite, "server 2 was killed while the suite ran")
            check(remote.returncode == 0,
                  f"the suite through HAProxy runs with a server killed mid-suite "
                  f"({remote_s:.1f} s; server 2 had logged {killed_after} bench.run) {err[-400:]}")
            retried = re.search(r"(\d+) attempts were sent again", out)
            check(retried is not None, f"runs cut off by the kill were sent again: {retried and retried.group(0)}")
            runs = [served(i) for i in (1, 2, 3)]
            check(runs[0] > 0 and runs[2] > 0, f"bench.run requests logged per server: {runs}")
            difference = first_difference(expected, masked_outputs(folder / "remote"))
            check(difference is None,
                  f"every output of the remote run equals the local run's, timings masked "
                  f"({difference})")

            # Shards (through the two servers left), merged: the unsharded run's outputs.
            for k in (1, 2, 3):
                run = bench(*SUITE, "--jobs", "2", "--endpoint", f"127.0.0.1:{port}", "--shard",
                            f"{k}/3", "--out", str(folder / f"shard{k}"), cwd=folder)
                check(run.returncode == 0 and (folder / f"shard{k}" / "shard.json").exists(),
                      f"shard {k}/3 runs {run.stderr[-300:]}")
        finally:
            stop = subprocess.run(["bash", str(script), "stop", "--dir", str(cluster)],
                                  capture_output=True, text=True, cwd=source)
            check(stop.returncode == 0, "the cluster stops")

        shards = [str(folder / f"shard{k}") for k in (1, 2, 3)]
        merge = subprocess.run([uamp, "bench", "merge", shards[2], shards[0], shards[1], "--out",
                                str(folder / "merged")], capture_output=True, text=True)
        check(merge.returncode == 0, f"the shards merge {merge.stderr[-300:]}")
        difference = first_difference(expected, masked_outputs(folder / "merged"))
        check(difference is None,
              f"the merged shards equal the unsharded run, timings masked ({difference})")

        other_suite = [{"7": "8", "6": "1"}.get(a, a) for a in SUITE]  # seed 8, 1 problem, 1 run
        other_seed = bench(*other_suite, "--shard", "1/3", "--out", str(folder / "other"),
                           cwd=folder)
        check(other_seed.returncode == 0, f"a shard of another seed runs {other_seed.stderr[-300:]}")
        for dirs, expected_message in (
                ([shards[0], shards[1]], "shard 3/3 is missing"),
                ([shards[0], shards[1], shards[1], shards[2]], "shard 2/3 is given twice"),
                ([str(folder / "other"), shards[1], shards[2]], "are shards of different suites"),
                ([shards[0], str(folder / "local")], "has no shard.json")):
            run = subprocess.run([uamp, "bench", "merge", *dirs, "--out", str(folder / "bad")],
                                 capture_output=True, text=True)
            check(run.returncode == 2 and expected_message in run.stderr,
                  f"merge of {[pathlib.Path(d).name for d in dirs]} exits 2: {run.stderr.strip()}")

        # A server with a shared token: refused without it or with another, served with it.
        token_file = folder / "token"
        token_file.write_text("bench-fleet-shared-secret-0123\n")
        token_file.chmod(0o600)
        server = subprocess.Popen([uamp, "serve", "--port", "0", "--workers", "1",
                                   "--token-file", str(token_file)],
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            endpoint = server.stdout.readline().split()[-1]
            small = [{"7": "8", "6": "1"}.get(a, a) for a in SUITE]
            wrong = folder / "wrong_token"
            wrong.write_text("not-the-shared-secret-at-all\n")
            wrong.chmod(0o600)
            for extra, message in (([], "it needs one (--token-file)"),
                                   (["--token-file", str(wrong)], "it is not its token")):
                run = bench(*small, "--endpoint", endpoint, *extra, "--out", str(folder / "bad"),
                            cwd=folder)
                check(run.returncode == 2 and message in run.stderr,
                      f"bench against a token server {' '.join(extra) or 'without a token'} "
                      f"exits 2: {run.stderr.strip()}")
            remote = bench(*small, "--endpoint", endpoint, "--token-file", str(token_file),
                           "--out", str(folder / "token_remote"), cwd=folder)
            alone = bench(*small, "--out", str(folder / "token_local"), cwd=folder)
            check(remote.returncode == 0 and alone.returncode == 0 and
                  first_difference(masked_outputs(folder / "token_local"),
                                   masked_outputs(folder / "token_remote")) is None,
                  f"with --token-file the server's runs equal the local ones {remote.stderr[-300:]}")
        finally:
            server.terminate()
            server.wait(timeout=30)

    print(f"{len(failures)} failed" if failures else "bench fleet test: every check passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
