"""uamp from Python: a client of `uamp serve` and the plan and simulation documents.

    PYTHONPATH=python python3 -c "import uamp; print(uamp.Client('127.0.0.1:7700').ping())"

`uamp.Client` speaks the JSON-RPC protocol (shared/spec/protocol.md) with the standard library;
`uamp.Plan` and `uamp.Simulation` wrap the documents (`from_dict`/`to_dict` round trips, numpy
arrays for trajectories and time series). See python/README.md.
"""

from .client import (BUSY, CANCELLED, INTERNAL_ERROR, INVALID_PARAMS, INVALID_REQUEST,
                     METHOD_NOT_FOUND, PARSE_ERROR, REQUEST_TOO_LARGE, SERVER_TIMEOUT, Busy,
                     Cancelled, Client, ConnectionLost, InvalidParams, Request, RequestTimeout,
                     RpcError, ServerTimeout)
from .documents import PLAN_FORMAT, SIMULATION_FORMAT, Plan, Simulation, StepPlan

__all__ = [
    "Client", "Request", "RpcError", "InvalidParams", "Cancelled", "ServerTimeout", "Busy",
    "RequestTimeout", "ConnectionLost", "Plan", "StepPlan", "Simulation", "PLAN_FORMAT",
    "SIMULATION_FORMAT", "PARSE_ERROR", "INVALID_REQUEST", "METHOD_NOT_FOUND", "INVALID_PARAMS",
    "INTERNAL_ERROR", "CANCELLED", "SERVER_TIMEOUT", "BUSY", "REQUEST_TOO_LARGE",
]
