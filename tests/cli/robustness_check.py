#!/usr/bin/env python3
"""End-to-end checks of `uamp robustness` on a bundled task (the real binary, real simulations).

Usage: robustness_check.py UAMP SOURCE_DIR

- Zero disturbance (no parameters: only the noise seed varies): every trial succeeds, and each
  trial's numbers are those of `uamp simulate` of the task with that trial's seed, whose document
  is byte-equal to the one `--trial K` writes.
- The same robustness.json for --jobs 1 and --jobs 2.
- Parameters: sampled values within their distributions, written into the trial's task.
- Bad parameter documents and options: exit 2, the problem's JSON Pointer on stderr.
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def run(args, expect=0, cwd=None):
    result = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
    check(result.returncode == expect,
          f"{' '.join(map(str, args))}: exit {result.returncode}, expected {expect}\n"
          f"stdout: {result.stdout[-2000:]}\nstderr: {result.stderr[-2000:]}")
    return result


def main():
    uamp, source = sys.argv[1], pathlib.Path(sys.argv[2])
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        # The bundled cabinet task with a shorter hover at the end (fewer simulated seconds).
        task = json.loads((source / "examples/cabinet.json").read_text())
        task["simulation"] = {"duration_margin_s": 0.5}
        task_path = tmp / "cabinet.json"
        task_path.write_text(json.dumps(task, indent=2))
        out = tmp / "out"
        trials = 4
        common = [uamp, "robustness", str(task_path), "--trials", str(trials), "--seed", "11",
                  "--out", str(out), "--no-timing"]

        # --- zero disturbance, one process ---------------------------------------------------
        first = run(common + ["--jobs", "1"])
        check("success 4/4" in first.stdout, f"summary line: {first.stdout}")
        doc = json.loads((out / "robustness.json").read_text())
        serial_bytes = (out / "robustness.json").read_bytes()
        check(doc["format"] == "uamp.robustness/1", "format")
        check(doc["success"]["successes"] == trials, f"100 % success: {doc['success']}")
        check(abs(doc["success"]["wilson95"][0] - 0.5101091635454027) < 1e-12, "Wilson 4/4")
        check(len(doc["trial_outcomes"]) == trials, "one outcome per trial")
        check(all(s["successes"] == trials for s in doc["steps"]), "every step succeeds")
        check(doc["failures"] == [], "no failures")
        seeds = [t["seed"] for t in doc["trial_outcomes"]]
        check(len(set(seeds)) == trials, f"distinct seeds {seeds}")
        for name in ("robustness.md", "success.svg", "position_error.svg", "attitude_error.svg",
                     "ee_error.svg", "plan.json"):
            check((out / name).is_file(), f"{name} written")
        check("Wilson 95 %" in (out / "robustness.md").read_text(), "robustness.md")

        for trial in doc["trial_outcomes"]:
            k = trial["trial"]
            # `uamp simulate` of the task with the trial's seed.
            seeded = json.loads(json.dumps(task))
            seeded["simulation"]["seed"] = trial["seed"]
            seeded_path = tmp / f"seeded-{k}.json"
            seeded_path.write_text(json.dumps(seeded, indent=2))
            sim_path = tmp / f"sim-{k}.json"
            run([uamp, "simulate", str(seeded_path), str(out / "plan.json"), "--no-timing", "-o",
                 str(sim_path)])
            sim = json.loads(sim_path.read_text())
            check(trial["status"] == sim["status"] == "success", f"trial {k} status")
            check(trial["simulated_s"] == sim["totals"]["simulated_s"], f"trial {k} simulated time")
            check(trial["errors"]["position_max_m"] == sim["tracking"]["position_max_m"],
                  f"trial {k} position max {trial['errors']['position_max_m']} vs "
                  f"{sim['tracking']['position_max_m']}")
            for i, (a, b) in enumerate(zip(trial["steps"], sim["steps"])):
                check(a["success"] == b["success"] and a["message"] == b["message"],
                      f"trial {k} step {i}: {a['message']} vs {b['message']}")
            # --trial K alone writes the same simulation document, and its task document.
            rerun = run(common + ["--plan", str(out / "plan.json"), "--trial", str(k)])
            check(f"trial {k} (seed {trial['seed']})" in rerun.stdout, f"trial {k} rerun output")
            check((out / f"trial-{k}.sim.json").read_bytes() == sim_path.read_bytes(),
                  f"trial {k}: trial-{k}.sim.json byte-equal to uamp simulate's")
            again = json.loads((out / f"trial-{k}.json").read_text())
            check(again == trial, f"trial {k}: --trial gives the same outcome")
            trial_task = json.loads((out / f"trial-{k}.task.json").read_text())
            check(trial_task["simulation"]["seed"] == trial["seed"], f"trial {k} task's seed")
        # The worst trials' command re-runs them.
        worst = doc["worst"][0]
        check(worst["command"].endswith(f"--trial {worst['trial']}"), f"command {worst['command']}")

        # --- the same with two worker processes ----------------------------------------------
        (out / "robustness.json").unlink()
        run(common + ["--plan", str(out / "plan.json"), "--jobs", "2"])
        parallel = json.loads((out / "robustness.json").read_text())
        for key in ("success", "steps", "errors", "failures", "trial_outcomes"):
            check(parallel[key] == doc[key], f"--jobs 2 gives the same {key}")
        # The commands differ by nothing either (the plan given is the one written).
        check((out / "robustness.json").read_bytes() == serial_bytes,
              "--jobs 2 writes the same robustness.json as --jobs 1")

        # --- parameters ------------------------------------------------------------------------
        params = {"format": "uamp.robustness-params/1",
                  "parameters": {"/simulation/delay_s": {"uniform": [0.015, 0.025]},
                                 "/simulation/allocation": {"choice": ["nullspace", "downwash_aware"]}}}
        params_path = tmp / "params.json"
        params_path.write_text(json.dumps(params))
        varied_out = tmp / "varied"
        run([uamp, "robustness", str(task_path), "--plan", str(out / "plan.json"), "--trials", "3",
             "--params", str(params_path), "--param", "/simulation/wind/0={\"normal\": {\"mean\": 0, \"std\": 0.3}}",
             "--out", str(varied_out), "--jobs", "2", "--no-timing"])
        varied = json.loads((varied_out / "robustness.json").read_text())
        check([p["pointer"] for p in varied["parameters"]] ==
              ["/simulation/delay_s", "/simulation/allocation", "/simulation/wind/0"], "parameters listed")
        for trial in varied["trial_outcomes"]:
            s = trial["sampled"]
            check(0.015 <= s["/simulation/delay_s"] < 0.025, f"delay {s}")
            check(s["/simulation/allocation"] in ("nullspace", "downwash_aware"), f"allocation {s}")
            check(isinstance(s["/simulation/wind/0"], float), f"wind {s}")
        run([uamp, "robustness", str(task_path), "--plan", str(out / "plan.json"), "--trials", "3",
             "--params", str(params_path), "--param", "/simulation/wind/0={\"normal\": {\"mean\": 0, \"std\": 0.3}}",
             "--out", str(varied_out), "--trial", "2", "--no-timing"], expect=0)
        trial_task = json.loads((varied_out / "trial-2.task.json").read_text())
        s = varied["trial_outcomes"][2]["sampled"]
        check(trial_task["simulation"]["delay_s"] == s["/simulation/delay_s"] and
              trial_task["simulation"]["wind"][0] == s["/simulation/wind/0"] and
              trial_task["simulation"]["allocation"] == s["/simulation/allocation"],
              "the trial's task document holds the sampled values")

        # --- bad parameters: exit 2 with the pointer ---------------------------------------------
        bad_cases = [
            ({"format": "uamp.robustness-params/1", "parameters": {"/simulation/gust": {"fixed": 1}}},
             "/parameters/~1simulation~1gust: trial 0: /simulation/gust = 1: unknown key \"gust\""),
            ({"format": "uamp.robustness-params/1", "parameters": {"/simulation/noise": {"uniform": [0, 1]}}},
             "/parameters/~1simulation~1noise: trial 0: /simulation/noise = 0."),
            ({"format": "uamp.robustness-params/1", "parameters": {"/simulation/delay_s": {"uniform": [1, 0]}}},
             "/parameters/~1simulation~1delay_s/uniform: low 1 is above high 0"),
            ({"format": "uamp.robustness-params/1", "parameters": {"/planner/seed": {"fixed": 1}}},
             "/parameters/~1planner~1seed: a parameter names a value under /simulation"),
            ({"format": "uamp.robustness-params/1", "parameters": {"/simulation/wind/7": {"fixed": 1}}},
             "no element \"7\""),
            ({"parameters": {}}, "/format: missing"),
        ]
        for document, expected in bad_cases:
            params_path.write_text(json.dumps(document))
            result = run([uamp, "robustness", str(task_path), "--plan", str(out / "plan.json"),
                          "--trials", "2", "--params", str(params_path), "--out", str(tmp / "bad")], expect=2)
            check(expected in result.stderr, f"stderr has {expected!r}: {result.stderr}")
        params_path.write_text("{\"format\": 1e999}")
        result = run([uamp, "robustness", str(task_path), "--trials", "2", "--params", str(params_path)], expect=2)
        check(f"{params_path}:1:" in result.stderr, f"syntax error located: {result.stderr}")
        result = run([uamp, "robustness", str(task_path), "--trials", "2", "--param", "/simulation/delay_s=[1"],
                     expect=2)
        check("--param /simulation/delay_s: the distribution is not JSON" in result.stderr, result.stderr)
        result = run([uamp, "robustness", str(task_path), "--trials", "2", "--trial", "2"], expect=2)
        check("--trial 2 is not one of the 2 trials" in result.stderr, result.stderr)
        # A plan of another task is bad input, as for `uamp simulate`.
        result = run([uamp, "robustness", str(source / "examples/drawer.json"), "--plan", str(out / "plan.json"),
                      "--trials", "2", "--out", str(tmp / "misfit")], expect=2)
        check(": invalid_" in result.stderr, f"a plan that does not fit: {result.stderr}")
        help_text = run([uamp, "robustness", "--help"]).stdout
        for option in ("--plan", "--trials", "--jobs", "--params", "--param", "--seed", "--out", "--trial"):
            check(option in help_text, f"--help lists {option}")

    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all robustness checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
