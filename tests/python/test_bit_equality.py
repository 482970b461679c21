"""A plan from Python equals `drcmpc plan`'s for the same request, bit for bit (states, controls,
risk and every other field but the measured times), for each planner and 0-4 obstacles."""
import math

import numpy as np
import pytest

import drcmpc
from conftest import cli_plan, snapshot_request


def _without_times(d):
    d = dict(d)
    d.pop("solve_ms")
    d["attempts"] = [{k: v for k, v in a.items() if k != "ms"} for a in d["attempts"]]
    return d


def _array(rows, null=-math.inf):
    return np.array([[null if v is None else v for v in row] for row in rows], dtype=np.float64)


@pytest.mark.parametrize("obstacles", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("kind", ["nmpc", "cmpc", "drcmpc"])
def test_python_plan_equals_cli_plan(kind, obstacles, drcmpc_bin, model_path, tmp_path):
    request = snapshot_request(kind, obstacles)
    code, cli = cli_plan(drcmpc_bin, request, tmp_path, model_path)
    assert code == 0, cli
    planner = drcmpc.Planner(kind, model=None if kind == "nmpc" else model_path)
    r = planner.plan(request)

    assert r.status == cli["status"] and r.iterations == cli["iterations"]
    # Bit for bit: the CLI prints doubles with 17 significant digits (round trip exact).
    assert np.array_equal(r.states, np.array(cli["states"])), (r.states, cli["states"])
    assert np.array_equal(r.controls, np.array(cli["controls"]))
    if kind == "drcmpc":
        assert np.array_equal(r.risk, _array(cli["risk"]).reshape(r.risk.shape))
        assert np.array_equal(r.epsilon_effective,
                              _array(cli.get("epsilon_effective", []), math.nan)
                              .reshape(r.epsilon_effective.shape), equal_nan=True)
    else:
        assert cli["risk"] == [] and r.risk.size == 0
    if obstacles:
        assert np.array_equal(r.predictions,
                              np.array([o["predicted"] for o in cli["obstacles"]]))
    # And every other field of the response, the measured times aside.
    assert _without_times(r.to_dict()) == _without_times(cli)


def test_a_reset_planner_plans_as_a_new_one(drcmpc_bin, model_path, tmp_path):
    """The CLI plans cold each time; a long-lived planner after reset_warm_start() agrees."""
    request = snapshot_request("drcmpc", 2)
    _, cli = cli_plan(drcmpc_bin, request, tmp_path, model_path)
    planner = drcmpc.Planner("drcmpc", model=model_path)
    first = planner.plan(request)
    planner.plan(request)  # warm from the first
    planner.reset_warm_start()
    again = planner.plan(request)
    for r in (first, again):
        assert np.array_equal(r.states, np.array(cli["states"]))
        assert np.array_equal(r.risk, _array(cli["risk"]))


def test_invalid_request_matches_the_cli_field(drcmpc_bin, tmp_path):
    request = snapshot_request("nmpc", 1)
    request["ego"]["v"] = -1.0
    code, cli = cli_plan(drcmpc_bin, request, tmp_path)
    assert code == 2 and cli["status"] == "invalid"
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.Planner("nmpc").plan(request)
    assert e.value.field == cli["field"] and str(e.value) == cli["message"]
