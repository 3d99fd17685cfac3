#!/usr/bin/env python3
"""The paper's claim, measured: each allocation method with the downwash physics on (and off), the
same plan and the same noise seeds side by side.

For each bundled TASK, plans it once (`uamp plan`, default planner seed), then simulates that plan
(`uamp simulate`) for every allocation method, downwash physics on and off, and noise seeds
1..SEEDS. Prints a Markdown table: physical successes, the median position RMSE over the run, the
median downwash exposure (generator-seconds in another's wake, summed over steps) and the lowest
thrust factor seen (bench/RESULTS.md, "Downwash physics and the allocation").

Usage: downwash_allocation.py [--uamp build/bin/uamp] [--seeds 10] [--tasks bulb,cabinet]
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

SOURCE = pathlib.Path(__file__).resolve().parents[2]
METHODS = ["pseudo_inverse", "nullspace", "downwash_aware"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--uamp", default=str(SOURCE / "build" / "bin" / "uamp"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--tasks", default="bulb,cabinet")
    args = parser.parse_args()
    print("| task | allocation | downwash physics | successes | position RMSE p50 [mm] | "
          "exposure p50 [generator·s] | lowest thrust factor |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="uamp_downwash_") as tmp:
        folder = pathlib.Path(tmp)
        for name in args.tasks.split(","):
            task = json.loads((SOURCE / "examples" / f"{name}.json").read_text())
            task_file = folder / f"{name}.json"
            task_file.write_text(json.dumps(task))
            plan_file = folder / f"{name}.plan.json"
            subprocess.run([args.uamp, "plan", str(task_file), "-o", str(plan_file)], check=True,
                           stdout=subprocess.DEVNULL, cwd=SOURCE)
            for downwash in (True, False):
                for method in METHODS:
                    successes, rmse, exposure, lowest = 0, [], [], 1.0
                    for seed in range(1, args.seeds + 1):
                        variant = json.loads(json.dumps(task))
                        variant.setdefault("simulation", {}).update(
                            {"allocation": method, "downwash": downwash, "seed": seed})
                        variant_file = folder / "variant.json"
                        variant_file.write_text(json.dumps(variant))
                        sim_file = folder / "sim.json"
                        subprocess.run([args.uamp, "simulate", str(variant_file), str(plan_file),
                                        "-o", str(sim_file), "--no-timing"],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                       cwd=SOURCE)
                        sim = json.loads(sim_file.read_text())
                        successes += sim["status"] == "success"
                        rmse.append(sim["tracking"]["position_rmse_m"] * 1e3)
                        exposure.append(sum(s["downwash"]["exposure_s"] for s in sim["steps"]))
                        lowest = min([lowest] + [s["downwash"]["min_thrust_factor"]
                                                 for s in sim["steps"]])
                    print(f"| {name} | {method} | {'on' if downwash else 'off'} | "
                          f"{successes}/{args.seeds} | {statistics.median(rmse):.1f} | "
                          f"{statistics.median(exposure):.2f} | {lowest:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
