"""A client of `uamp serve` (JSON-RPC 2.0 over TCP, one JSON value per line; shared/spec/protocol.md),
standard library only (numpy for the documents' arrays).

    import uamp
    with uamp.Client("127.0.0.1:7700") as client:
        plan = client.plan("examples/cabinet.json", timeout_s=120)      # a uamp.Plan
        simulation = client.simulate("examples/cabinet.json", plan)    # a uamp.Simulation

Many requests may be in flight on one connection (`submit` returns a `Request` at once; answers
come in completion order and are matched by id). A server error raises `RpcError` (or one of its
subclasses below) carrying the JSON-RPC `code`, `message` and `data`. A client-side timeout
(`timeout=` on a call or on `Request.result`) cancels the request on the server and raises
`RequestTimeout`. Thread-safe: one Client may be shared by threads.
"""

import itertools
import json
import os
import pathlib
import socket
import threading

from .documents import Plan, Simulation

# The protocol's error codes (shared/spec/protocol.md).
PARSE_ERROR = -32700
INVALID_REQUEST = -32600
METHOD_NOT_FOUND = -32601
INVALID_PARAMS = -32602
INTERNAL_ERROR = -32603
CANCELLED = -32800
SERVER_TIMEOUT = -32001
BUSY = -32002
REQUEST_TOO_LARGE = -32003
UNAUTHORIZED = -32004


class RpcError(Exception):
    """An error answer of the server: `code`, `message` and `data` (None when absent)."""

    def __init__(self, code, message, data=None):
        super().__init__(f"{message} (JSON-RPC error {code})")
        self.code = code
        self.message = message
        self.data = data

    @property
    def problems(self):
        """For invalid params (-32602): the [{pointer, message}] list, else []."""
        if isinstance(self.data, dict):
            return list(self.data.get("problems", []))
        return []


class InvalidParams(RpcError):
    """-32602: e.g. a task document with problems (`problems` names each by JSON Pointer)."""


class Cancelled(RpcError):
    """-32800: the request was cancelled (by `cancel`, or the server shut down)."""


class ServerTimeout(RpcError):
    """-32001: the request's `timeout_s` ran out on the server."""


class Busy(RpcError):
    """-32002: the server's queue is full (`data` has its limits)."""


class Unauthorized(RpcError):
    """-32004: the server needs a token (`Client(token=...)`) and this one's was missing or wrong."""


class RequestTimeout(TimeoutError):
    """The client stopped waiting (its `timeout`); the request was cancelled on the server."""


class ConnectionLost(ConnectionError):
    """The connection closed before the answer came."""


_ERRORS = {INVALID_PARAMS: InvalidParams, CANCELLED: Cancelled, SERVER_TIMEOUT: ServerTimeout,
           BUSY: Busy, UNAUTHORIZED: Unauthorized}


def _error(error):
    error = error if isinstance(error, dict) else {}
    code = error.get("code", INTERNAL_ERROR)
    return _ERRORS.get(code, RpcError)(code, error.get("message", "unknown error"), error.get("data"))


def _parse_address(address):
    if isinstance(address, tuple):
        return address[0], int(address[1])
    host, sep, port = str(address).rpartition(":")
    if not sep or not port.isdigit():
        raise ValueError(f"an address is HOST:PORT, not {address!r}")
    return host.strip("[]") or "127.0.0.1", int(port)


def _task_document(task):
    """A task given as a dict, a JSON text, or a path to a task file (relative model paths in the
    file stay as written: the server resolves them under its --models folder)."""
    if isinstance(task, dict):
        return task
    if isinstance(task, os.PathLike) or (isinstance(task, str) and not task.lstrip().startswith("{")):
        return json.loads(pathlib.Path(task).read_text(encoding="utf-8"))
    if isinstance(task, str):
        return json.loads(task)
    to_dict = getattr(task, "to_dict", None)
    if callable(to_dict):
        return to_dict()
    raise TypeError(f"a task is a dict, a JSON text or a path, not {type(task).__name__}")


class Request:
    """A request in flight. `result(timeout)` waits for its answer (raising as Client.call does);
    `cancel()` asks the server to stop it."""

    def __init__(self, client, request_id, method):
        self._client = client
        self.id = request_id
        self.method = method
        self._done = threading.Event()
        self._answer = None

    def _deliver(self, answer):
        self._answer = answer
        self._done.set()

    def done(self):
        return self._done.is_set()

    def cancel(self):
        """True when the server still had the request in flight (it then answers Cancelled)."""
        if self.done():
            return False
        return self._client.cancel(self.id)

    def result(self, timeout=None):
        if not self._done.wait(timeout):
            try:
                self.cancel()
            except (ConnectionError, RpcError, TimeoutError):
                pass  # the connection is gone: nothing runs for it any more
            raise RequestTimeout(f"no answer to {self.method} (id {self.id}) within {timeout} s; "
                                 f"it was cancelled on the server")
        answer = self._answer
        if isinstance(answer, BaseException):
            raise answer
        if "error" in answer:
            raise _error(answer["error"])
        return answer.get("result")


class Client:
    """A connection to `uamp serve`. `address` is "HOST:PORT" or (host, port); `timeout` [s] is
    the default wait of every call (None: no limit); `token` is the server's shared secret
    (`uamp serve --token-file`), sent with every request (None: the server needs none)."""

    def __init__(self, address="127.0.0.1:7700", timeout=None, connect_timeout=10.0, token=None):
        self.address = _parse_address(address)
        self.timeout = timeout
        if token is not None and not isinstance(token, str):
            raise TypeError("the token must be a string")
        self._token = token
        self._socket = socket.create_connection(self.address, timeout=connect_timeout)
        self._socket.settimeout(None)
        self._reader = self._socket.makefile("r", encoding="utf-8", newline="\n")
        self._write_lock = threading.Lock()
        self._lock = threading.Lock()
        self._pending = {}  # id -> Request, or a frozenset of ids -> (Request of the batch)
        self._ids = itertools.count(1)
        self._closed = False
        self._thread = threading.Thread(target=self._read_answers, name="uamp-client", daemon=True)
        self._thread.start()

    # -- the connection --------------------------------------------------------------------

    def close(self):
        """Closes the connection; requests still waiting raise ConnectionLost."""
        if self._closed:
            return
        self._closed = True
        try:
            self._socket.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self._socket.close()
        self._thread.join(timeout=5)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _send(self, value):
        line = json.dumps(value, separators=(",", ":"), allow_nan=False) + "\n"
        with self._write_lock:
            if self._closed:
                raise ConnectionLost("the client is closed")
            self._socket.sendall(line.encode("utf-8"))

    def _read_answers(self):
        try:
            for line in self._reader:
                try:
                    answer = json.loads(line)
                except ValueError:
                    continue
                self._dispatch(answer)
        except (OSError, ValueError):
            pass
        with self._lock:
            pending, self._pending = self._pending, {}
        lost = ConnectionLost(f"the connection to {self.address[0]}:{self.address[1]} closed")
        for request in pending.values():
            request._deliver(lost)

    def _dispatch(self, answer):
        with self._lock:
            if isinstance(answer, list):
                ids = frozenset(a.get("id") for a in answer if isinstance(a, dict))
                request = self._pending.pop(ids, None)
            elif isinstance(answer, dict) and answer.get("id") is not None:
                request = self._pending.pop(answer["id"], None)
            else:
                # An error without id (a line the server could not read): the oldest request.
                key = next(iter(self._pending), None)
                request = self._pending.pop(key) if key is not None else None
        if request is not None:
            request._deliver(answer)

    # -- generic calls ---------------------------------------------------------------------

    _NO_ID = object()

    def _message(self, method, params, request_id=_NO_ID):
        """One JSON-RPC request object (a notification without `request_id`), with the token."""
        message = {"jsonrpc": "2.0", "method": method}
        if request_id is not Client._NO_ID:
            message["id"] = request_id
        if params is not None:
            message["params"] = params
        if self._token is not None:
            message["token"] = self._token
        return message

    def submit(self, method, params=None):
        """Sends a request and returns its Request at once."""
        request_id = next(self._ids)
        request = Request(self, request_id, method)
        message = self._message(method, params, request_id)
        with self._lock:
            self._pending[request_id] = request
        try:
            self._send(message)
        except OSError as e:
            with self._lock:
                self._pending.pop(request_id, None)
            raise ConnectionLost(str(e)) from e
        return request

    def call(self, method, params=None, timeout=None):
        """Sends a request and waits for its result (`timeout` [s], else the client's)."""
        return self.submit(method, params).result(self.timeout if timeout is None else timeout)

    def notify(self, method, params=None):
        """A notification: sent, never answered."""
        self._send(self._message(method, params))

    def batch(self, calls, timeout=None):
        """Sends [(method, params), ...] as one batch; returns, in the same order, each result or
        the RpcError it answered (not raised, so that one failure does not hide the others)."""
        calls = list(calls)
        if not calls:
            raise ValueError("a batch needs at least one call")
        ids = [next(self._ids) for _ in calls]
        messages = []
        for request_id, (method, params) in zip(ids, calls):
            messages.append(self._message(method, params, request_id))
        request = Request(self, tuple(ids), "batch")
        with self._lock:
            self._pending[frozenset(ids)] = request
        self._send(messages)
        wait = self.timeout if timeout is None else timeout
        if not request._done.wait(wait):
            for request_id in ids:
                self.cancel(request_id)
            raise RequestTimeout(f"no answer to the batch within {wait} s; it was cancelled")
        answer = request._answer
        if isinstance(answer, BaseException):
            raise answer
        by_id = {a.get("id"): a for a in answer if isinstance(a, dict)}
        out = []
        for request_id in ids:
            a = by_id.get(request_id, {"error": {"code": INTERNAL_ERROR, "message": "no answer"}})
            out.append(_error(a["error"]) if "error" in a else a.get("result"))
        return out

    # -- the protocol's methods ------------------------------------------------------------

    def ping(self, timeout=None):
        return self.call("ping", None, timeout)

    def server_info(self, timeout=None):
        return self.call("server.info", None, timeout)

    def validate(self, task, timeout=None):
        """{"valid": bool, "problems": [{pointer, message}], "warnings": [...]}."""
        return self.call("task.validate", {"task": _task_document(task)}, timeout)

    def cancel(self, request_id):
        """Cancels a request of this connection; True when it was still in flight."""
        answer = self.submit("cancel", {"id": request_id}).result(30)
        return bool(answer.get("cancelled")) if isinstance(answer, dict) else False

    def _task_params(self, task, timeout_s):
        params = {"task": _task_document(task)}
        if timeout_s is not None:
            params["timeout_s"] = timeout_s
        return params

    def submit_plan(self, task, timeout_s=None):
        """`plan` in flight (a Request whose result is the plan document)."""
        return self.submit("plan", self._task_params(task, timeout_s))

    def plan(self, task, timeout_s=None, timeout=None):
        """The task's plan (a Plan; a failed plan is a Plan with a failure status)."""
        return Plan(self.call("plan", self._task_params(task, timeout_s), timeout))

    def simulate(self, task, plan, timeout_s=None, timeout=None):
        """The closed-loop simulation of `plan` (a Plan or a plan document) as a Simulation."""
        params = self._task_params(task, timeout_s)
        params["plan"] = plan.to_dict() if isinstance(plan, Plan) else plan
        return Simulation(self.call("simulate", params, timeout))

    def plan_and_simulate(self, task, timeout_s=None, timeout=None):
        """(Plan, Simulation)."""
        result = self.call("plan_and_simulate", self._task_params(task, timeout_s), timeout)
        return Plan(result["plan"]), Simulation(result["simulation"])

    def execute(self, task, max_replans_per_step=None, replan_budget_s=None, timeout_s=None, timeout=None):
        """`execute`: (the uamp.exec/1 document as a dict, the first Plan, the whole flight's Simulation)."""
        params = self._task_params(task, timeout_s)
        if max_replans_per_step is not None:
            params["max_replans_per_step"] = max_replans_per_step
        if replan_budget_s is not None:
            params["replan_budget_s"] = replan_budget_s
        result = self.call("execute", params, timeout)
        return result["execution"], Plan(result["plan"]), Simulation(result["simulation"])
