#!/usr/bin/env python3
"""A bundled goal task plans the same steps as its step-by-step counterpart.

Usage: goal_plan_check.py UAMP SOURCE_DIR NAME   plans examples/NAME_goal.json and examples/NAME.json
                                                 with `uamp plan --no-timing` (each in its own process:
                                                 OMPL's generator is process-global) and exits 0 when
                                                 the plan documents' steps are identical, 1 otherwise.
"""

import json
import pathlib
import subprocess
import sys
import tempfile


def plan(uamp: str, task: pathlib.Path, out: pathlib.Path) -> dict:
    subprocess.run([uamp, "plan", str(task), "-o", str(out), "--no-timing"], check=True,
                   stdout=subprocess.DEVNULL)
    return json.loads(out.read_text(encoding="utf-8"))


def main() -> int:
    uamp, source, name = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[3]
    with tempfile.TemporaryDirectory() as tmp:
        goal = plan(uamp, source / "examples" / f"{name}_goal.json", pathlib.Path(tmp) / "goal.json")
        steps = plan(uamp, source / "examples" / f"{name}.json", pathlib.Path(tmp) / "steps.json")
    if goal["status"] != "success" or "goal_planning" not in goal:
        print(f"{name}_goal: {goal['status']}: {goal['message']}")
        return 1
    if goal["steps"] != steps["steps"]:
        print(f"{name}_goal plans other steps than {name}: "
              f"{[s['action'] for s in goal['steps']]} vs {[s['action'] for s in steps['steps']]}")
        return 1
    print(f"{name}_goal: the {len(goal['steps'])} steps of {name}, identical; symbolic plan "
          f"{goal['goal_planning']['attempts'][-1]['actions']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
