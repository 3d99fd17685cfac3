"""The native library from Python (uamp.load_task, plan, simulate): validation problems with their
pointers, documents equal to the command line's byte for byte, round trips, repeatability in one
process. Needs PYTHONPATH=<build>/python."""

import json
import pathlib
import subprocess

import pytest

import uamp
from test_client import EXECUTABLE, SOURCE

BUNDLED = ["cabinet", "drawer", "bulb"]


def test_a_bad_task_raises_task_error_with_the_pointer():
    task = json.loads((SOURCE / "examples" / "cabinet.json").read_text())
    task["steps"][3]["object"] = "no_such_object"
    task["planner"]["sampler"] = "RRT*"
    with pytest.raises(uamp.TaskError) as raised:
        uamp.load_task(task)
    pointers = [pointer for pointer, _ in raised.value.problems]
    assert "/steps/3/object" in pointers and "/planner/sampler" in pointers, raised.value.problems
    assert "/steps/3/object" in str(raised.value)


def test_a_file_that_is_not_json_raises_task_error(tmp_path):
    (tmp_path / "bad.json").write_text('{"format": "uamp.task/1",')
    with pytest.raises(uamp.TaskError):
        uamp.load_task(tmp_path / "bad.json")
    with pytest.raises(OSError):
        uamp.load_task(tmp_path / "missing.json")


def test_planner_options_override_and_are_validated():
    task = uamp.load_task(SOURCE / "examples" / "bulb.json")
    assert task.canonical()["planner"]["seed"] == task.document["planner"].get("seed", 0)
    with pytest.raises(uamp.TaskError) as raised:
        uamp.plan(task, waypoints=1)
    assert [p for p, _ in raised.value.problems] == ["/planner/waypoints"]


@pytest.mark.parametrize("name", BUNDLED)
def test_plan_and_simulation_equal_the_command_lines_byte_for_byte(name, tmp_path):
    path = SOURCE / "examples" / f"{name}.json"
    subprocess.run([EXECUTABLE, "plan", str(path), "--no-timing", "-o", str(tmp_path / "plan.json")],
                   check=True, capture_output=True)
    subprocess.run([EXECUTABLE, "simulate", str(path), str(tmp_path / "plan.json"), "--no-timing",
                    "-o", str(tmp_path / "sim.json")], capture_output=True)
    task = uamp.load_task(path)
    plan = uamp.plan(task, include_timing=False)
    assert plan.succeeded, plan.message
    assert plan.to_json() == (tmp_path / "plan.json").read_text()
    again = uamp.plan(task, include_timing=False)  # the same in one process, after another plan
    assert again.to_json() == plan.to_json()
    simulation = uamp.simulate(task, plan, include_timing=False)
    assert simulation.to_json() == (tmp_path / "sim.json").read_text()
    assert simulation.succeeded, simulation.message
    # Round trips of every document.
    assert uamp.Plan.from_dict(plan.to_dict()).to_dict() == json.loads(plan.to_json())
    assert uamp.Simulation.from_dict(simulation.to_dict()).to_dict() == json.loads(simulation.to_json())
    assert uamp.load_task(task.canonical()).canonical() == task.canonical()


def test_a_plan_read_back_from_its_document_flies_the_same():
    task = uamp.load_task(SOURCE / "examples" / "bulb.json")
    plan = uamp.plan(task, include_timing=False)
    first = uamp.simulate(task, plan, include_timing=False)
    second = uamp.simulate(task, uamp.Plan.from_dict(plan.to_dict()), include_timing=False)
    assert first.to_dict() == second.to_dict()


def test_a_malformed_plan_is_a_value_error():
    task = uamp.load_task(SOURCE / "examples" / "bulb.json")
    with pytest.raises(ValueError):
        uamp.simulate(task, {"format": "uamp.plan/1", "steps": "none"})
