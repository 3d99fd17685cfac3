"""uamp.Client against a real `uamp serve` on a free loopback port, and the document classes.

Environment: UAMP_EXECUTABLE (the uamp binary; default build/bin/uamp) and UAMP_SOURCE_DIR (the
repository; default two folders up).
"""

import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import uamp

SOURCE = pathlib.Path(os.environ.get("UAMP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXECUTABLE = os.environ.get("UAMP_EXECUTABLE", str(SOURCE / "build" / "bin" / "uamp"))
CABINET = SOURCE / "examples" / "cabinet.json"

HOP = {"format": "uamp.task/1", "name": "hop",
       "start": {"base": {"xyz": [0, 0, 1.0]}},
       "scene": [{"name": "floor", "box": {"size": [6, 6, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
                 {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0},
                  "pose": {"xyz": [0.8, 0, 1.0]}}],
       "steps": [{"action": "goto", "base": {"xyz": [1.6, 0.1, 1.0]}}],
       "planner": {"seed": 3, "waypoints": 12}}


@pytest.fixture(scope="module")
def server():
    """`uamp serve --port 0 --workers 2`; yields its "127.0.0.1:PORT"."""
    process = subprocess.Popen([EXECUTABLE, "serve", "--port", "0", "--workers", "2"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()  # "listening on 127.0.0.1:PORT"
        assert line.startswith("listening on "), f"the server said {line!r}"
        address = line.split()[-1]
        # Keep draining its log so that it never blocks on a full pipe.
        threading.Thread(target=lambda: [None for _ in process.stderr], daemon=True).start()
        yield address
    finally:
        process.terminate()
        process.wait(timeout=30)


@pytest.fixture
def client(server):
    with uamp.Client(server, timeout=120) as c:
        yield c


def test_ping_and_info(client):
    assert client.ping() == {"pong": True}
    info = client.server_info()
    assert "plan" in info["methods"] and info["workers"] == 2


def test_validate_reports_the_pointer_of_a_bad_step(client):
    task = json.loads(CABINET.read_text())
    assert client.validate(task)["valid"] is True
    task["steps"][3]["object"] = "no_such_object"
    answer = client.validate(task)
    assert answer["valid"] is False
    assert any(p["pointer"] == "/steps/3/object" for p in answer["problems"]), answer


def test_a_bad_task_in_plan_raises_invalid_params_with_the_pointer(client):
    task = dict(HOP, steps=[{"action": "goto", "base": {"xyz": [1, 0, "high"]}}])
    with pytest.raises(uamp.InvalidParams) as raised:
        client.plan(task)
    assert raised.value.code == uamp.INVALID_PARAMS
    assert any(p["pointer"].startswith("/task/steps/0/base") for p in raised.value.problems), \
        raised.value.problems


def test_an_unknown_method_raises_with_its_code(client):
    with pytest.raises(uamp.RpcError) as raised:
        client.call("no.such.method")
    assert raised.value.code == uamp.METHOD_NOT_FOUND


def test_plan_equals_the_command_lines_plan_apart_from_timing(client, tmp_path):
    plan = client.plan(HOP)
    assert isinstance(plan, uamp.Plan) and plan.succeeded
    (tmp_path / "hop.json").write_text(json.dumps(HOP))
    subprocess.run([EXECUTABLE, "plan", str(tmp_path / "hop.json"), "--no-timing", "-o",
                    str(tmp_path / "plan.json")], check=True, capture_output=True)
    cli = json.loads((tmp_path / "plan.json").read_text())

    def without_timing(value):
        if isinstance(value, dict):
            return {k: without_timing(v) for k, v in value.items() if k != "timing"}
        if isinstance(value, list):
            return [without_timing(v) for v in value]
        return value

    assert without_timing(plan.to_dict()) == without_timing(cli)


def test_execute(client):
    execution, plan, simulation = client.execute(HOP, max_replans_per_step=2, replan_budget_s=10)
    assert execution["format"] == "uamp.exec/1"
    assert execution["status"] == "success", execution["message"]
    assert execution["options"] == {"max_replans_per_step": 2, "replan_budget_s": 10}
    assert len(execution["attempts"]) == len(simulation.steps) == len(plan.steps)
    with pytest.raises(uamp.InvalidParams):
        client.execute(HOP, max_replans_per_step=-1)


def test_documents_round_trip(client):
    plan, simulation = client.plan_and_simulate(HOP)
    assert uamp.Plan.from_dict(plan.to_dict()).to_dict() == plan.to_dict()
    assert uamp.Plan.from_json(json.dumps(plan.to_dict())).to_dict() == plan.to_dict()
    assert uamp.Simulation.from_dict(simulation.to_dict()).to_dict() == simulation.to_dict()
    with pytest.raises(ValueError):
        uamp.Plan.from_dict(simulation.to_dict())


def test_sampling_reproduces_the_knots_and_the_simulated_reference(client):
    plan, simulation = client.plan_and_simulate(HOP)
    step = plan.steps[0]
    q, qd = step.sample(step.times)
    np.testing.assert_allclose(q, step.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(qd, step.velocities, rtol=0, atol=1e-12)
    # Between the knots: the curve's derivative is the sampled velocity (central differences).
    t = np.linspace(0.01, step.duration - 0.01, 50)
    dt = 1e-6
    q_plus, _ = step.sample(t + dt)
    q_minus, _ = step.sample(t - dt)
    _, qd_mid = step.sample(t)
    np.testing.assert_allclose((q_plus - q_minus) / (2 * dt), qd_mid, rtol=0, atol=1e-5)
    # The simulation's reference base position is this trajectory (the step starts at t = 0).
    times = simulation["t"]
    inside = times <= step.duration
    q_ref, _ = step.sample(times[inside])
    x = step.joints.index("base_x")
    np.testing.assert_allclose(simulation["ref_x"][inside], q_ref[:, x], rtol=0, atol=1e-6)


def test_many_requests_in_flight_and_a_batch(client):
    requests = [client.submit("ping") for _ in range(20)]
    assert all(r.result(30) == {"pong": True} for r in requests)
    answers = client.batch([("ping", None), ("no.such.method", None), ("task.validate", {"task": HOP})])
    assert answers[0] == {"pong": True}
    assert isinstance(answers[1], uamp.RpcError) and answers[1].code == uamp.METHOD_NOT_FOUND
    assert answers[2]["valid"] is True


def test_cancel_stops_a_running_plan(client):
    task = json.loads(CABINET.read_text())
    request = client.submit_plan(task)
    time.sleep(0.3)
    assert request.cancel() is True
    with pytest.raises(uamp.Cancelled) as raised:
        request.result(30)
    assert raised.value.code == uamp.CANCELLED


def test_a_client_timeout_cancels_the_request_on_the_server(client):
    task = json.loads(CABINET.read_text())
    started = time.monotonic()
    with pytest.raises(uamp.RequestTimeout):
        client.plan(task, timeout=0.2)
    assert time.monotonic() - started < 10
    assert client.ping() == {"pong": True}  # the connection stays usable


def test_a_server_timeout_raises_server_timeout(client):
    task = json.loads(CABINET.read_text())
    with pytest.raises(uamp.ServerTimeout):
        client.plan(task, timeout_s=0.05)


def test_bad_addresses_are_refused_clearly():
    with pytest.raises(ValueError):
        uamp.Client("localhost")
    with pytest.raises(OSError):
        uamp.Client("127.0.0.1:1", connect_timeout=2)


def test_a_token_server_needs_the_clients_token(tmp_path):
    token = "a-python-shared-secret-0123456789"
    token_file = tmp_path / "token"
    token_file.write_text(token + "\n")
    token_file.chmod(0o600)
    process = subprocess.Popen([EXECUTABLE, "serve", "--port", "0", "--workers", "1",
                                "--token-file", str(token_file)],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        address = process.stdout.readline().split()[-1]
        with uamp.Client(address, timeout=60) as anonymous:
            assert anonymous.ping()
            with pytest.raises(uamp.Unauthorized) as raised:
                anonymous.server_info()
            assert raised.value.code == uamp.UNAUTHORIZED
        with uamp.Client(address, timeout=60, token="wrong-" + token) as wrong:
            with pytest.raises(uamp.Unauthorized, match="wrong"):
                wrong.plan(HOP)
        with uamp.Client(address, timeout=60, token=token) as right:
            assert right.server_info()["token_required"] is True
            assert right.plan(HOP).status == "success"
            results = right.batch([("server.info", None), ("ping", None)])
            assert results[0]["token_required"] is True and results[1] == {"pong": True}
    finally:
        process.terminate()
        process.wait(timeout=30)
