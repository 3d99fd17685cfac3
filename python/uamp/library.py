"""The planner and the simulator in this process (the native module uamp._native, built into
<build>/python/uamp; import with PYTHONPATH=<build>/python).

    task = uamp.load_task("examples/cabinet.json")        # or a dict; raises uamp.TaskError
    plan = uamp.plan(task, seed=3)                         # a uamp.Plan (planner options override)
    simulation = uamp.simulate(task, plan)                 # a uamp.Simulation

The documents are those of `uamp plan` and `uamp simulate`, byte for byte (`plan.to_json()`), for
the same task and seeds, whatever else the process planned before. The GIL is released while
planning or simulating: Python threads plan in parallel.
"""

import copy
import json
import os
import pathlib

from .documents import Plan, Simulation


class TaskError(ValueError):
    """A task document with problems: `problems` is the list of (pointer, message), JSON Pointers
    into the document (e.g. "/steps/3/object")."""

    def __init__(self, problems):
        self.problems = [tuple(p) for p in problems]
        lines = [f"{pointer or '(document)'}: {message}" for pointer, message in self.problems]
        super().__init__("the task has problems:\n  " + "\n  ".join(lines))


def _native():
    try:
        from . import _native as native  # noqa: PLC0415
    except ImportError as e:
        raise ImportError("uamp's native module is not built here: build with scripts/setup.sh and "
                          "use PYTHONPATH=<build>/python (the client, uamp.Client, needs no build)") from e
    return native


class Task:
    """A validated task: `document` (the dict it was made from), `name`, `warnings` ((pointer,
    message) pairs that do not stop planning), `canonical()` (every default explicit)."""

    def __init__(self, document, native, base_dir):
        self.document = document
        self._native = native
        self._base_dir = base_dir
        self.warnings = []

    name = property(lambda self: self._native.name)

    @classmethod
    def from_dict(cls, document):
        """load_task(document)."""
        return load_task(document)

    def canonical(self):
        return json.loads(self._native.canonical_json())

    def with_options(self, planner=None, simulation=None):
        """The same task with planner / simulation options replaced (validated again)."""
        document = copy.deepcopy(self.document)
        if planner:
            document.setdefault("planner", {}).update(planner)
        if simulation:
            document.setdefault("simulation", {}).update(simulation)
        return _parse(document, self._base_dir)

    def to_dict(self):
        return copy.deepcopy(self.document)

    def __repr__(self):
        return f"Task({self.name!r}, {self._native.num_steps} steps)"


def _parse(document, base_dir):
    native, problems, warnings = _native().parse_task(json.dumps(document), base_dir)
    if native is None:
        raise TaskError(problems)
    task = Task(document, native, base_dir)
    task.warnings = [tuple(w) for w in warnings]
    return task


def load_task(path_or_dict):
    """A task from a file (relative paths in it resolve against its folder) or from a dict (relative
    paths resolve against the working directory). Raises TaskError with every problem's pointer,
    OSError when the file cannot be read, ValueError when it is not JSON."""
    if isinstance(path_or_dict, Task):
        return path_or_dict
    if isinstance(path_or_dict, dict):
        return _parse(copy.deepcopy(path_or_dict), os.getcwd())
    path = pathlib.Path(path_or_dict)
    text = path.read_text(encoding="utf-8")
    try:
        document = json.loads(text)
    except ValueError as e:
        raise TaskError([("", f"not JSON: {e}")]) from e
    return _parse(document, str(path.resolve().parent))


def plan(task, include_timing=True, **planner_options):
    """The task's plan (a Plan; a failed plan has a failure status). Keyword arguments replace the
    task's planner options (seed=, sampler=, optimizer=, waypoints=, ...)."""
    task = load_task(task)
    if planner_options:
        task = task.with_options(planner=planner_options)
    return Plan.from_json(_native().plan(task._native, include_timing))


def simulate(task, plan_, include_timing=True, **simulation_options):
    """The closed-loop simulation of `plan_` (a Plan or a plan document) as a Simulation. Keyword
    arguments replace the task's simulation options (seed=, noise=, delay_s=, ...)."""
    task = load_task(task)
    if simulation_options:
        task = task.with_options(simulation=simulation_options)
    text = plan_.to_json() if isinstance(plan_, Plan) else json.dumps(plan_)
    return Simulation.from_json(_native().simulate(task._native, text, include_timing))


def plan_and_simulate(task, include_timing=True, **planner_options):
    """(Plan, Simulation): the plan, then its flight (also when it failed: up to its failing step)."""
    task = load_task(task)
    made = plan(task, include_timing, **planner_options)
    return made, simulate(task, made, include_timing)
