#!/usr/bin/env python3
"""Runs a tiny `uamp bench` suite (one problem, every configuration) twice with the same seed and checks its documents:
the OMPL logs parse with ompl_benchmark_statistics into a database holding every configuration
and every run, summary.json lists the same configurations, the plots exist, and the second run
has the same problems and, for the deterministic configurations, the same results."""

import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile

UAMP, STATISTICS = sys.argv[1], sys.argv[2]
# A sanitizer build (CMake passes --sanitizer-build) plans 35-50x slower; the same checks run on
# one run per configuration and a shorter sampling budget (counted in work, so the same searches
# as the normal build's with that budget), which RRTConnect's ~30 ms for this step still fits.
SANITIZER_BUILD = "--sanitizer-build" in sys.argv[3:]
SAMPLERS = ["RRTConnect", "RRTstar", "BITstar", "PRM", "KPIECE1"]
CONFIGURATIONS = sorted(f"{m}_{s}_{r}" for m in ["vkc", "decoupled"] for s in SAMPLERS
                        for r in ["simplifier", "nlopt"])
# RRTConnect stops at its first solution and uses only OMPL's seeded RNG; NLopt's stage ends on
# its evaluation limit (its wall-clock limit is a safety net far above this step's ~50 ms).
DETERMINISTIC = ["vkc_RRTConnect_simplifier", "vkc_RRTConnect_nlopt"]
TASK_CONFIGURATIONS = sorted(f"{m}_RRTConnect_{r}" for m in ["vkc", "decoupled"]
                             for r in ["simplifier", "nlopt"])
RUNS = 1 if SANITIZER_BUILD else 2
TIME_S = "0.1" if SANITIZER_BUILD else "0.5"
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def bench(out, task_runs):
    # The first step of the cabinet task (RRTConnect needs ~30 ms of CPU for it, far within the
    # budget even on a loaded machine), every configuration of the cross product.
    command = [UAMP, "bench", "--suite", "paper", "--runs", str(RUNS), "--seed", "7",
               "--time", TIME_S, "--jobs", "2", "--max-problems", "1",
               "--samplers", ",".join(SAMPLERS), "--refinements", "simplifier,nlopt",
               "--models", "vkc,decoupled", "--task-runs", str(task_runs), "--out", out]
    done = subprocess.run(command, capture_output=True, text=True, timeout=900)
    print(done.stdout)
    check(done.returncode == 0, f"uamp bench exited {done.returncode}: {done.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def database(out):
    logs = sorted(os.path.join(out, "logs", f) for f in os.listdir(os.path.join(out, "logs")))
    check(len(logs) == 1, f"expected one log, found {logs}")
    db = os.path.join(out, "bench.db")
    done = subprocess.run([STATISTICS] + logs + ["-d", db], capture_output=True, text=True)
    check(done.returncode == 0, f"ompl_benchmark_statistics failed: {done.stdout} {done.stderr}")
    return sqlite3.connect(db)


def lengths(connection, configuration):
    rows = connection.execute(
        "SELECT runs.solved, runs.optimized_solution_length FROM runs JOIN plannerConfigs "
        "ON runs.plannerid = plannerConfigs.id WHERE plannerConfigs.name = ? ORDER BY runs.id",
        (configuration,)).fetchall()
    return rows


root = tempfile.mkdtemp(prefix="uamp_bench_test_")
try:
    first, second = os.path.join(root, "a"), os.path.join(root, "b")
    summary = bench(first, 1)
    db = database(first)
    names = sorted(r[0] for r in db.execute("SELECT name FROM plannerConfigs"))
    check(names == CONFIGURATIONS, f"configurations in the database: {names}")
    for name in CONFIGURATIONS:
        count = db.execute("SELECT COUNT(*) FROM runs JOIN plannerConfigs ON runs.plannerid = "
                           "plannerConfigs.id WHERE plannerConfigs.name = ?", (name,)).fetchone()[0]
        check(count == RUNS, f"{name}: {count} runs in the database, expected {RUNS}")
    columns = [r[1] for r in db.execute("PRAGMA table_info(runs)")]
    for column in ["time", "status", "solved", "solution_length", "optimized_solution_length",
                   "min_clearance", "mean_clearance", "max_chain_error", "goal_error",
                   "sampling_time", "optimization_time"]:
        check(column in columns, f"no column {column} in runs: {columns}")
    solved = db.execute("SELECT COUNT(*) FROM runs JOIN plannerConfigs ON runs.plannerid = "
                        "plannerConfigs.id WHERE plannerConfigs.name = 'vkc_RRTConnect_simplifier' "
                        "AND solved = 1").fetchone()[0]
    check(solved == RUNS, f"vkc_RRTConnect_simplifier solved {solved}/{RUNS} of cabinet/00_pick")
    # A configuration the planner cannot run is recorded as failed runs, never as solved ones
    # without a plan: a solved run has a length.
    unsolved_lengths = db.execute("SELECT COUNT(*) FROM runs WHERE solved = 1 AND "
                                  "optimized_solution_length IS NULL").fetchone()[0]
    check(unsolved_lengths == 0, f"{unsolved_lengths} solved runs without a length")
    check(db.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 1, "one experiment")
    check(sorted(c["name"] for c in summary["configurations"]) == CONFIGURATIONS,
          "summary.json configurations")
    check(len(summary["vkc_vs_decoupled"]) == 10 and len(summary["nlopt_vs_simplifier"]) == 10,
          "ratio rows")
    for plot in ["success_rate.svg", "time.svg", "length.svg", "smoothness.svg", "clearance.svg"]:
        path = os.path.join(first, "plots", plot)
        check(os.path.exists(path) and open(path).read().startswith("<svg"), f"plot {plot}")
    check(os.path.getsize(os.path.join(first, "summary.md")) > 500, "summary.md")

    # Whole tasks: every bundled task with every whole-task configuration, planned and simulated.
    whole = summary["whole_tasks"]
    check(sorted((w["task"], w["configuration"]) for w in whole) ==
          sorted((t, c) for t in ["cabinet", "drawer", "bulb"] for c in TASK_CONFIGURATIONS),
          f"whole tasks: {[(w['task'], w['configuration']) for w in whole]}")
    for w in whole:
        check(w["statistics"]["runs"] == 1 and w["statistics"]["crashed"] == 0,
              f"whole task {w['task']} {w['configuration']}: {w['statistics']}")
    cabinet = [w["statistics"] for w in whole
               if w["task"] == "cabinet" and w["configuration"] == "vkc_RRTConnect_nlopt"]
    check(len(cabinet) == 1 and cabinet[0]["planned"] == 1 and cabinet[0]["physically_succeeded"] == 1
          and cabinet[0]["median_position_rmse_m"] is not None
          and cabinet[0]["median_position_rmse_m"] < 0.02,
          f"the cabinet task with the default configuration plans and flies: {cabinet}")
    check("## Whole tasks in closed loop" in open(os.path.join(first, "summary.md")).read(),
          "summary.md has the whole-task table")

    again = bench(second, 0)
    check(again["whole_tasks"] == [], "--task-runs 0 runs no whole task")
    db2 = database(second)
    check([(p["name"], p["description"]) for p in summary["problems"]] ==
          [(p["name"], p["description"]) for p in again["problems"]], "same problems")
    for name in DETERMINISTIC:
        a, b = lengths(db, name), lengths(db2, name)
        check(a == b, f"{name}: results differ for the same seed: {a} vs {b}")
        check(all(r[0] == 1 for r in a), f"{name}: not every run solved: {a}")
finally:
    shutil.rmtree(root, ignore_errors=True)

print("FAILED" if failures else "OK", len(failures), "failures")
sys.exit(1 if failures else 0)
