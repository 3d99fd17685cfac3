#!/usr/bin/env python3
"""Execution with replanning under seeded faults: `uamp execute` on the bundled cabinet task
(examples/cabinet.json, steps) and its goal version (examples/cabinet_goal.json, replanned from its
goals), N seeded faults per family, each run with replanning (--max-replans-per-step 3) and without
it (0), in J worker processes (each execution is one process on one core). Reports per task and
family the completion rate of both (Wilson 95 % intervals), the replans per run, the replan latency
(each replan's latency_s: how long the robot waits before it flies on, p50, p95, max), the replans'
whole planning time (planning_time_s, p50 and p95) and the task restarts (always 0 by construction;
counted from the documents).

Tasks: cabinet, drawer, bulb (examples/<task>.json) and their goal versions (<task>_goal).
Families (the fault's parameters drawn from the run's seed with Python's random.Random):
  toy_moved    the carried object (the toy; the bulb) moved 5-10 cm in a random horizontal
               direction just before its pick
  door_pushed  the operated joint pushed back after its release, before the toy's pick: the
               cabinet door to a value uniform in [0.4, 1.1] rad, the drawer to [0.05, 0.18] m
               (not for the bulb)
  grip_lost    the grip's holding force scaled by a value uniform in [0.3, 0.6] as the object is
               picked (it slips out as it is lifted)
Every run also has its own sensor-noise seed (the run's seed).

Usage: exec_bench.py UAMP [--runs N] [--jobs J] [--families a,b] [--tasks cabinet,cabinet_goal] [--out DIR]
Writes DIR/runs.jsonl (one line per run) and DIR/summary.md; prints the summary.
"""
import argparse
import concurrent.futures
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))


# Per bundled task: the object moved or dropped and the step that picks it; the operated joint (its
# object, name and the range it is pushed back into after its release before that pick).
TASKS = {
    "cabinet": {"object": "toy", "pick": 3, "joint": ("cabinet", "door_hinge", 0.4, 1.1)},
    "drawer": {"object": "toy", "pick": 3, "joint": ("chest", "drawer_slider", 0.05, 0.18)},
    "bulb": {"object": "bulb", "pick": 0, "joint": None},
}


def task_info(task_name):
    return TASKS[task_name[:-len("_goal")] if task_name.endswith("_goal") else task_name]


def fault_of(task_name, family, seed):
    """The fault of `family` for run `seed` of `task_name`, or None when the task has no such fault."""
    info = task_info(task_name)
    rng = random.Random(f"{family}:{seed}")
    if family == "toy_moved":
        a, d = rng.uniform(-math.pi, math.pi), rng.uniform(0.05, 0.10)
        return {"type": "object_pose_offset", "before_step": info["pick"], "object": info["object"],
                "translation_m": [round(d * math.cos(a), 6), round(d * math.sin(a), 6), 0.0]}
    if family == "door_pushed":
        if info["joint"] is None:
            return None
        obj, joint, lo, hi = info["joint"]
        return {"type": "object_joint_value", "before_step": info["pick"], "object": obj, "joint": joint,
                "value": round(rng.uniform(lo, hi), 6)}
    if family == "grip_lost":
        return {"type": "grip_force", "before_step": info["pick"], "scale": round(rng.uniform(0.3, 0.6), 6),
                "duration_s": 20}
    raise ValueError(family)


def run_one(uamp, task_name, family, seed, replans, tmp):
    task = json.load(open(os.path.join(SOURCE, "examples", task_name + ".json")))
    task["simulation"] = {"seed": seed, "faults": [fault_of(task_name, family, seed)]}
    out = os.path.join(tmp, f"{task_name}-{family}-{seed}-{replans}")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "task.json")
    json.dump(task, open(path, "w"))
    t0 = time.monotonic()
    r = subprocess.run([uamp, "execute", path, "--output", out, "--max-replans-per-step", str(replans)],
                       capture_output=True, text=True, timeout=900)
    wall = time.monotonic() - t0
    try:
        doc = json.load(open(os.path.join(out, "exec.json")))
    except (OSError, ValueError):
        return {"task": task_name, "family": family, "seed": seed, "replanning": replans > 0, "status": "error", "exit": r.returncode,
                "stderr": r.stderr[-500:], "wall_s": wall, "replans": [], "restarts": 0}
    return {"task": task_name, "family": family, "seed": seed, "replanning": replans > 0, "status": doc["status"],
            "message": doc["message"], "exit": r.returncode, "wall_s": wall,
            "replans": [{"status": p["status"], "mode": p["mode"], "planning_time_s": p["planning_time_s"],
                         "latency_s": p["latency_s"], "steps": len(p["steps"])}
                        for p in doc["replans"]],
            "restarts": doc["totals"]["task_restarts"], "attempts": doc["totals"]["attempts"]}


def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = p + z * z / (2 * n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, (c - h) / d), min(1.0, (c + h) / d))


def quantile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    i = q * (len(v) - 1)
    lo, hi = math.floor(i), math.ceil(i)
    return v[lo] + (v[hi] - v[lo]) * (i - lo)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("uamp")
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--families", default="toy_moved,door_pushed,grip_lost")
    ap.add_argument("--tasks", default="cabinet,cabinet_goal")
    ap.add_argument("--out", default="exec-bench")
    args = ap.parse_args()
    families = args.families.split(",")
    tasks = args.tasks.split(",")
    os.makedirs(args.out, exist_ok=True)
    results = []
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(run_one, args.uamp, t, f, s, r, tmp)
                   for t in tasks for f in families if fault_of(t, f, 1) is not None
                   for s in range(1, args.runs + 1) for r in (3, 0)]
        for future in concurrent.futures.as_completed(futures):
            results.append(future.result())
    total_wall = time.monotonic() - t0
    results.sort(key=lambda r: (r["task"], r["family"], r["seed"], not r["replanning"]))
    with open(os.path.join(args.out, "runs.jsonl"), "w") as f:
        for r in results:
            f.write(json.dumps(r) + "\n")
    lines = [f"`exec_bench.py --runs {args.runs} --jobs {args.jobs} --tasks {args.tasks}`: {len(results)} executions in {total_wall:.0f} s wall",
             "",
             "| task | family | runs | completed with replanning | without | replans per run (mean) | replan latency p50 / p95 / max [s] | replan planning time p50 / p95 [s] | restarts |",
             "|---|---|---|---|---|---|---|---|---|"]
    all_latencies, all_planning = [], []
    for task in tasks:
        for family in families:
            if fault_of(task, family, 1) is None:
                continue
            on = [r for r in results if r["task"] == task and r["family"] == family and r["replanning"]]
            off = [r for r in results if r["task"] == task and r["family"] == family and not r["replanning"]]
            k_on = sum(r["status"] == "success" for r in on)
            k_off = sum(r["status"] == "success" for r in off)
            done = [p for r in on for p in r["replans"] if p["status"] != "refused"]
            lat = [p["latency_s"] for p in done]
            plan = [p["planning_time_s"] for p in done]
            all_latencies += lat
            all_planning += plan
            lo_on, hi_on = wilson(k_on, len(on))
            lo_off, hi_off = wilson(k_off, len(off))
            lines.append(f"| {task} | {family} | {len(on)} | {k_on}/{len(on)} = {100 * k_on / max(1, len(on)):.0f} % "
                         f"[{100 * lo_on:.0f}, {100 * hi_on:.0f}] | {k_off}/{len(off)} = {100 * k_off / max(1, len(off)):.0f} % "
                         f"[{100 * lo_off:.0f}, {100 * hi_off:.0f}] | {len(done) / max(1, len(on)):.2f} | "
                         f"{quantile(lat, 0.5):.3f} / {quantile(lat, 0.95):.3f} / {max(lat) if lat else float('nan'):.3f} | "
                         f"{quantile(plan, 0.5):.2f} / {quantile(plan, 0.95):.2f} | "
                         f"{sum(r['restarts'] for r in on + off)} |")
    lines.append("")
    lines.append(f"All replans: {len(all_latencies)}, latency p50 {quantile(all_latencies, 0.5):.3f} s, "
                 f"p95 {quantile(all_latencies, 0.95):.3f} s, max {max(all_latencies) if all_latencies else float('nan'):.3f} s; "
                 f"whole planning time p50 {quantile(all_planning, 0.5):.2f} s, p95 {quantile(all_planning, 0.95):.2f} s.")
    failed = [r for r in results if r["replanning"] and r["status"] != "success"]
    if failed:
        lines.append("")
        lines.append("Runs not completed with replanning:")
        for r in failed:
            lines.append(f"- {r['task']} {r['family']} seed {r['seed']}: {r['status']}: {r.get('message', r.get('stderr', ''))[:300]}")
    text = "\n".join(lines) + "\n"
    open(os.path.join(args.out, "summary.md"), "w").write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
