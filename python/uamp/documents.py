"""The plan and simulation documents (uamp.plan/1, uamp.sim/1; proto/README.md) as Python objects.

A `Plan` or `Simulation` keeps the document it was made from: `to_dict()` gives it back unchanged
(`Plan.from_dict(d).to_dict() == d`), so nothing is lost on the way from the server or the
command line to a notebook and back. The accessors add numpy views: a step's trajectory knots and
its sampling at any times, the simulation's time series by column.

Frames and units as in the documents: SI units and radians; trajectory variables are the six
virtual base joints (base_x ... base_yaw), the arm and gripper joints and the held object's joints
("<object>/<joint>"), in each step's `joints` order.
"""

import copy
import json

import numpy as np

PLAN_FORMAT = "uamp.plan/1"
SIMULATION_FORMAT = "uamp.sim/1"


def _document(value, expected_format, what):
    if isinstance(value, (str, bytes)):
        value = json.loads(value)
    if not isinstance(value, dict):
        raise TypeError(f"a {what} document is a JSON object, not {type(value).__name__}")
    if value.get("format") != expected_format:
        raise ValueError(f"not a {what} document: format is {value.get('format')!r}, "
                         f"expected {expected_format!r}")
    return copy.deepcopy(value)


class StepPlan:
    """One step of a plan: its action, status, variables and timed trajectory (cubic Hermite
    curve over the knots, exactly as uamp/model/trajectory.h evaluates it)."""

    def __init__(self, document):
        self._d = document
        trajectory = document.get("trajectory") or {}
        self.times = np.asarray(trajectory.get("times", []), dtype=float)
        n = len(document.get("joints", []))
        self.positions = np.asarray(trajectory.get("positions", []), dtype=float).reshape(-1, n)
        self.velocities = np.asarray(trajectory.get("velocities", []), dtype=float).reshape(-1, n)

    index = property(lambda self: self._d.get("index"))
    action = property(lambda self: self._d.get("action"))
    status = property(lambda self: self._d.get("status"))
    message = property(lambda self: self._d.get("message", ""))
    joints = property(lambda self: list(self._d.get("joints", [])))
    metrics = property(lambda self: dict(self._d.get("metrics", {})))

    @property
    def duration(self):
        """[s] the trajectory's length, 0 without one."""
        return float(self.times[-1]) if len(self.times) else 0.0

    def has_trajectory(self):
        return len(self.times) > 0

    def sample(self, times):
        """Positions and velocities at `times` (seconds from the step's start; a number or an
        array), each an array of shape (len(times), len(joints)). Before 0 the first knot at rest,
        after the end the last knot at rest. Raises ValueError for a step without a trajectory."""
        if not self.has_trajectory():
            raise ValueError(f"step {self.index} ({self.action}) has no trajectory: {self.status}")
        t = np.atleast_1d(np.asarray(times, dtype=float))
        q = np.empty((len(t), self.positions.shape[1]))
        qd = np.zeros_like(q)
        if len(self.times) == 1:
            q[:] = self.positions[0]
            return q, qd
        end = self.times[-1]
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)
        h = (self.times[k + 1] - self.times[k])[:, None]
        s = ((t - self.times[k])[:, None]) / h
        s2, s3 = s * s, s * s * s
        q_a, q_b = self.positions[k], self.positions[k + 1]
        v_a, v_b = self.velocities[k], self.velocities[k + 1]
        q[:] = ((2 * s3 - 3 * s2 + 1) * q_a + (s3 - 2 * s2 + s) * h * v_a +
                (-2 * s3 + 3 * s2) * q_b + (s3 - s2) * h * v_b)
        qd[:] = 6 * s * (1 - s) * (q_b - q_a) / h + (3 * s2 - 4 * s + 1) * v_a + (3 * s2 - 2 * s) * v_b
        before, after = t < 0.0, t > end
        q[before], qd[before] = self.positions[0], 0.0
        q[after], qd[after] = self.positions[-1], 0.0
        return q, qd

    def __repr__(self):
        return f"StepPlan({self.index}, {self.action!r}, {self.status!r}, {self.duration:.2f} s)"


class _Document:
    """A document kept as it was read; subclasses name its format."""

    FORMAT = ""
    WHAT = ""

    def __init__(self, document, text=None):
        self._d = _document(document, self.FORMAT, self.WHAT)
        self._text = text

    @classmethod
    def from_dict(cls, document):
        return cls(document)

    @classmethod
    def from_json(cls, text):
        """The document of `text`; to_json() gives back these bytes."""
        return cls(json.loads(text), text)

    def to_dict(self):
        return copy.deepcopy(self._d)

    def to_json(self):
        """The JSON text it was read from, else the document written with json.dumps."""
        return self._text if self._text is not None else json.dumps(self._d, indent=1)

    status = property(lambda self: self._d.get("status"))
    message = property(lambda self: self._d.get("message", ""))

    @property
    def succeeded(self):
        return self.status == "success"


class Plan(_Document):
    """A plan document (`uamp.plan/1`)."""

    FORMAT = PLAN_FORMAT
    WHAT = "plan"

    def __init__(self, document, text=None):
        super().__init__(document, text)
        self.steps = [StepPlan(step) for step in self._d.get("steps", [])]

    failed_step = property(lambda self: self._d.get("failed_step", -1))
    task = property(lambda self: self._d.get("task"))
    totals = property(lambda self: dict(self._d.get("totals", {})))
    warnings = property(lambda self: list(self._d.get("warnings", [])))

    def __repr__(self):
        return f"Plan({self.task!r}, {self.status!r}, {len(self.steps)} steps)"


class Simulation(_Document):
    """A simulation document (`uamp.sim/1`), its time series as numpy columns."""

    FORMAT = SIMULATION_FORMAT
    WHAT = "simulation"

    def __init__(self, document, text=None):
        super().__init__(document, text)
        series = self._d.get("timeseries") or {}
        self.columns = list(series.get("columns", []))
        data = np.asarray(series.get("data", []), dtype=float)
        self.timeseries = {name: (data[:, i] if data.size else np.empty(0))
                           for i, name in enumerate(self.columns)}
        self.rate_hz = series.get("rate_hz")

    steps = property(lambda self: copy.deepcopy(self._d.get("steps", [])))
    tracking = property(lambda self: dict(self._d.get("tracking", {})))

    def __getitem__(self, column):
        """The time series column `column` ("t", "x", "ref_x", "T_1", ...) as a numpy array."""
        return self.timeseries[column]

    def __repr__(self):
        return f"Simulation({self._d.get('task')!r}, {self.status!r}, {len(self.columns)} columns)"
