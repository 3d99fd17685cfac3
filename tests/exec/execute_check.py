#!/usr/bin/env python3
"""`uamp execute` end to end, in real processes: the bundled cabinet task with its toy moved before
the pick. With replanning the execution completes (exit 0) and records its replans; with replanning
off it fails (exit 1); two runs with --no-timing write the same exec.json and sim.json byte for byte;
the report marks the replans on its timeline; bad options and bad faults exit 2 naming them.

Usage: execute_check.py UAMP SOURCE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile


def run(uamp, *args):
    return subprocess.run([uamp, "execute", *args], capture_output=True, text=True, timeout=240)


def main():
    uamp, source = sys.argv[1], sys.argv[2]
    failures = []

    def check(condition, what):
        if not condition:
            failures.append(what)
            print("FAIL:", what)

    task = json.load(open(os.path.join(source, "examples", "cabinet.json")))
    task["simulation"] = {"faults": [{"type": "object_pose_offset", "before_step": 3, "object": "toy",
                                      "translation_m": [0.05, 0.05, 0.0]}]}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "task.json")
        json.dump(task, open(path, "w"))
        outputs = []
        for name in ("a", "b"):
            out = os.path.join(tmp, name)
            r = run(uamp, path, "--output", out, "--no-timing")
            print(r.stdout)
            check(r.returncode == 0, f"run {name}: exit {r.returncode}, stderr: {r.stderr}")
            outputs.append(out)
        for f in ("exec.json", "plan.json", "sim.json", "timeseries.csv", "report.html"):
            check(os.path.exists(os.path.join(outputs[0], f)), f"{f} written")
        doc = json.load(open(os.path.join(outputs[0], "exec.json")))
        check(doc["format"] == "uamp.exec/1", "format uamp.exec/1")
        check(doc["status"] == "success", f"status success, got {doc['status']}: {doc['message']}")
        check(doc["totals"]["replans"] >= 1, "at least one replan")
        check(doc["totals"]["task_restarts"] == 0, "no restart")
        check(doc["totals"]["replan_time_s"] == 0, "--no-timing writes the replan time as 0")
        check(all(r["planning_time_s"] == 0 for r in doc["replans"]), "--no-timing: planning_time_s 0")
        check(doc["faults"] and doc["faults"][0]["applied"], "the fault acted")
        check(any(a["cut_short"] for a in doc["attempts"]), "the monitor cut the pick short")
        for f in ("exec.json", "sim.json"):
            same = open(os.path.join(outputs[0], f), "rb").read() == open(os.path.join(outputs[1], f), "rb").read()
            check(same, f"{f} byte-identical over two runs")
        sim = json.load(open(os.path.join(outputs[0], "sim.json")))
        check(len(sim["steps"]) == len(doc["attempts"]), "one simulated step per attempt")
        check("task_steps" in sim, "sim.json names the task step of each flown step")
        page = open(os.path.join(outputs[0], "report.html")).read()
        check('"events":[{' in page.replace(" ", ""), "the report embeds the replan markers")

        r = run(uamp, path, "--output", os.path.join(tmp, "off"), "--no-timing", "--max-replans-per-step", "0")
        check(r.returncode == 1, f"replanning off: exit 1, got {r.returncode}")
        off = json.load(open(os.path.join(tmp, "off", "exec.json")))
        check(off["status"] == "failed", "replanning off: status failed")
        check("replanning is off" in off["message"], "replanning off: the message says so")

        r = run(uamp, path, "--output", os.path.join(tmp, "bad"), "--replan-budget-s", "0")
        check(r.returncode == 2 and "replan_budget_s" in r.stderr, f"budget 0: exit 2, got {r.returncode} {r.stderr}")
        task["simulation"]["faults"][0]["translation_m"] = [0.05, 0.05]
        json.dump(task, open(path, "w"))
        r = run(uamp, path, "--output", os.path.join(tmp, "bad"))
        check(r.returncode == 2 and "/simulation/faults/0/translation_m" in r.stderr,
              f"bad fault: exit 2 naming its pointer, got {r.returncode} {r.stderr}")
        help_text = subprocess.run([uamp, "execute", "--help"], capture_output=True, text=True).stdout
        for option in ("--output", "--max-replans-per-step", "--replan-budget-s", "--no-timing"):
            check(option in help_text, f"--help lists {option}")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
