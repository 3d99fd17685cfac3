"""uamp from Python: the planner and simulator in this process, a client of `uamp serve`, and
the plan and simulation documents.

    PYTHONPATH=build/python python3 -c "import uamp; print(uamp.plan('examples/cabinet.json').status)"

`uamp.load_task`, `uamp.plan`, `uamp.simulate` and `uamp.plan_and_simulate` run the library (the
native module, built by scripts/setup.sh into build/python); `uamp.Client` speaks the JSON-RPC
protocol (shared/spec/protocol.md) with the standard library only; `uamp.Plan` and
`uamp.Simulation` wrap the documents both return (`from_dict`/`to_dict` round trips, numpy arrays
for trajectories and time series). See python/README.md.
"""

from .client import (BUSY, CANCELLED, INTERNAL_ERROR, INVALID_PARAMS, INVALID_REQUEST,
                     METHOD_NOT_FOUND, PARSE_ERROR, REQUEST_TOO_LARGE, SERVER_TIMEOUT, UNAUTHORIZED,
                     Busy, Cancelled, Client, ConnectionLost, InvalidParams, Request,
                     RequestTimeout, RpcError, ServerTimeout, Unauthorized)
from .documents import PLAN_FORMAT, SIMULATION_FORMAT, Plan, Simulation, StepPlan
from .library import Task, TaskError, load_task, plan, plan_and_simulate, simulate

__all__ = [
    "load_task", "plan", "simulate", "plan_and_simulate", "Task", "TaskError", "Client", "Request", "RpcError", "InvalidParams", "Cancelled", "ServerTimeout", "Busy", "Unauthorized",
    "RequestTimeout", "ConnectionLost", "Plan", "StepPlan", "Simulation", "PLAN_FORMAT",
    "SIMULATION_FORMAT", "PARSE_ERROR", "INVALID_REQUEST", "METHOD_NOT_FOUND", "INVALID_PARAMS",
    "INTERNAL_ERROR", "CANCELLED", "SERVER_TIMEOUT", "BUSY", "REQUEST_TOO_LARGE", "UNAUTHORIZED",
]
