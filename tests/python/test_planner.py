"""drcmpc.Planner, PlannerConfig and PlanResponse: good and bad input, array dtypes and shapes."""
import json

import numpy as np
import pytest

import drcmpc
from conftest import snapshot_request

EGO = [0.0, 0.5, 0.0, 10.0]
OBSTACLE = [10.0, 0.5, 0.0, 1.0]


def test_version_is_the_cli_version(drcmpc_bin):
    import subprocess

    out = subprocess.run([drcmpc_bin, "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"drcmpc {drcmpc.__version__}"


def test_nmpc_plan_from_keywords_has_documented_arrays():
    p = drcmpc.Planner("nmpc")
    r = p.plan(ego=np.array(EGO), obstacles=np.array([OBSTACLE]), v_ref=15.0)
    assert r.status == "solved" and r.ok and r.planner == "nmpc"
    n = p.config.horizon
    assert r.states.dtype == np.float64 and r.states.shape == (n + 1, 4)
    assert r.controls.dtype == np.float64 and r.controls.shape == (n, 2)
    assert r.predictions.dtype == np.float64 and r.predictions.shape == (1, n, 2)
    assert r.obstacle_ids == ["obstacle-1"] and r.predictors == ["constant_velocity"]
    # NMPC has no DR quantities: empty, not missing.
    assert r.risk.shape == (0, 0) and r.epsilon.shape == (0,)
    assert r.epsilon_effective.shape == (0, 0) and r.dr_support_margin.shape == (0, 0)
    assert r.dr_support == "" and r.model_name == ""
    np.testing.assert_array_equal(r.states[0], EGO)  # x(0) is the request's state
    # Constant-velocity predictions: 1 m/s east for 0.1 s a step.
    np.testing.assert_allclose(r.predictions[0, :, 0], 10.0 + 0.1 * np.arange(1, n + 1))
    assert r.iterations > 0 and r.solve_ms > 0 and r.attempts and r.attempts[-1]["status"] == "ok"


def test_states_and_controls_are_read_only_views_that_outlive_the_response():
    r = drcmpc.Planner("nmpc").plan(ego=EGO)
    states = r.states
    assert not states.flags.writeable and not states.flags.owndata
    with pytest.raises(ValueError):
        states[0, 0] = 1.0
    first = states.copy()
    del r  # the array keeps the response alive
    np.testing.assert_array_equal(states, first)


def test_drcmpc_plan_arrays(model):
    p = drcmpc.Planner("drcmpc", model=model)
    r = p.plan(snapshot_request("drcmpc", obstacles=2))
    n = p.config.horizon
    assert r.status in ("solved", "solved_soft")
    assert r.risk.dtype == np.float64 and r.risk.shape == (2, n)
    assert (r.risk <= 1e-6).all(), r.risk
    assert r.epsilon.shape == (n,) and (r.epsilon == 0.1).all()
    assert r.epsilon_effective.shape == (2, n) and (r.epsilon_effective >= 0.1).all()
    assert r.predictions.shape == (2, n, 2) and r.predictors == ["ckme", "ckme"]
    assert r.dr_support == "reachable" and r.model_name == model.name


def test_to_dict_is_the_json_api_response(model):
    r = drcmpc.Planner("cmpc", model=model).plan(snapshot_request("cmpc"))
    d = r.to_dict()
    assert d["status"] == r.status and d["planner"] == "cmpc"
    np.testing.assert_array_equal(np.array(d["states"]), r.states)
    np.testing.assert_array_equal(np.array(d["controls"]), r.controls)
    assert d["model"] == {"name": model.name, "version": model.version}
    json.dumps(d, allow_nan=False)  # plain JSON: no NaN or infinity


def test_keyword_forms_equal_the_dict_form(model):
    p = drcmpc.Planner("drcmpc", model=model)
    by_dict = p.plan(snapshot_request("drcmpc"))
    p.reset_warm_start()
    by_keywords = p.plan(ego=np.array(EGO), u_prev=np.zeros(2), obstacles=np.array([OBSTACLE]),
                         v_ref=15.0, epsilon=0.1, request_id="drcmpc-1")
    np.testing.assert_array_equal(by_dict.states, by_keywords.states)
    np.testing.assert_array_equal(by_dict.risk, by_keywords.risk)
    assert by_keywords.request_id == "drcmpc-1"
    # numpy scalars and float32 arrays are numbers too; ids for array rows.
    p.reset_warm_start()
    r = p.plan(ego=np.array(EGO, dtype=np.float32), obstacles=[OBSTACLE],
               obstacle_ids=["truck"], epsilon=np.float64(0.1), v_ref=np.int64(15))
    assert r.obstacle_ids == ["truck"] and r.status in ("solved", "solved_soft")


def test_warm_start_and_reset():
    p = drcmpc.Planner("nmpc")
    first = p.plan(ego=EGO, obstacles=[OBSTACLE])
    assert not first.warm_started
    second = p.plan(ego=first.states[1], u_prev=first.controls[0], obstacles=[OBSTACLE])
    assert second.warm_started
    p.reset_warm_start()
    again = p.plan(ego=EGO, obstacles=[OBSTACLE])
    assert not again.warm_started
    np.testing.assert_array_equal(again.states, first.states)


@pytest.mark.parametrize("kwargs, field", [
    ({"ego": [0.0, 0.5, 0.0, -1.0]}, "ego.v"),
    ({"ego": [0.0, 0.5, 0.0]}, "ego"),
    ({"ego": {"px": 0, "py": 0.5, "theta": 0}}, "ego.v"),
    ({"ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10, "vx": 1}}, "ego.vx"),
    ({"ego": [float("nan"), 0.5, 0.0, 10.0]}, "ego.px"),
    ({"ego": ["a", 0.5, 0.0, 10.0]}, "ego.px"),
    ({}, "ego"),
    ({"ego": EGO, "obstacles": [[1.0, 2.0]]}, "obstacles[0]"),
    ({"ego": EGO, "obstacles": [{"px": 10, "py": 0.5, "theta": 0, "v": 1}]}, "obstacles[0].id"),
    ({"ego": EGO, "obstacles": [OBSTACLE], "obstacle_ids": ["a", "b"]}, "obstacle_ids"),
    ({"ego": EGO, "u_prev": [1.0]}, "u_prev"),
    ({"ego": EGO, "alpha": "x"}, "alpha"),
    ({"ego": EGO, "epsilon": "lots"}, "epsilon"),
    ({"ego": EGO, "speed": 3}, "speed"),
    ({"ego": EGO, "planner": "drcmpc"}, "planner"),
    ({"ego": EGO, "v_ref": object()}, "v_ref"),
    ({"ego": EGO, "report_support": 1}, "report_support"),  # a bool, strictly
    ({"ego": EGO, "obstacles": [{"id": "a", "class": 7, "px": 10, "py": 0.5, "theta": 0, "v": 1}]},
     "obstacles[0].class"),
])
def test_bad_requests_raise_field_errors(kwargs, field):
    p = drcmpc.Planner("nmpc")
    with pytest.raises(drcmpc.FieldError) as e:
        p.plan(**kwargs)
    assert isinstance(e.value, ValueError)
    assert e.value.field == field, str(e.value)
    assert str(e.value).startswith(field + ": "), str(e.value)
    # Nothing changed: the planner still plans, cold.
    r = p.plan(ego=EGO)
    assert r.status == "solved" and not r.warm_started


def test_dial_and_support_properties_without_them():
    r = drcmpc.Planner("nmpc").plan(ego=EGO, obstacles=[OBSTACLE], report_support=True)
    assert r.saturation_radius.shape == (0, 0) and r.distance_to_distributions.shape == (0, 0)
    assert r.dr_centre == "" and r.dr_kernel_length == 0.0
    assert r.support == [[]]  # one obstacle, no DR rows
    assert all(a["evaluation_errors"] == 0 for a in r.attempts)


SUPPORT_RESPONSE = {
    "request_id": "support-1", "status": "solved", "planner": "drcmpc",
    "obstacles": [{"id": "lead", "predictor": "ckme", "predicted": [[10.1, 0.5], [10.2, 0.5]],
                   "support": [
                       {"samples": [[10.0, 0.4], [10.3, 0.6]], "weights": [0.25, 0.75],
                        "cells": []},
                       {"samples": [[10.1, 0.45]], "weights": [0.5, 0.5],
                        "box": [[9.0, -0.5], [11.5, 1.75]], "cells": [[9.5, 0.0]]}]}],
    "saturation_radius": [[0.75, None]], "distance_to_distributions": [[0.125, 0.25]],
    "dr_centre": "embedding", "dr_kernel_length": 1.5,
    "attempts": [{"kind": "cold", "status": "ok", "iterations": 9, "ms": 2.5,
                  "evaluation_errors": 4}],
}


def test_support_and_the_dial_read_back_from_a_dict():
    r = drcmpc.PlanResponse.from_dict(SUPPORT_RESPONSE)
    np.testing.assert_array_equal(r.saturation_radius, [[0.75, np.nan]])
    np.testing.assert_array_equal(r.distance_to_distributions, [[0.125, 0.25]])
    assert r.dr_centre == "embedding" and r.dr_kernel_length == 1.5
    assert r.attempts[0]["evaluation_errors"] == 4
    (steps,) = r.support
    assert len(steps) == 2
    np.testing.assert_array_equal(steps[0]["samples"], [[10.0, 0.4], [10.3, 0.6]])
    np.testing.assert_array_equal(steps[0]["weights"], [0.25, 0.75])
    assert steps[0]["box"] is None and steps[0]["cells"].shape == (0, 2)
    np.testing.assert_array_equal(steps[1]["box"], [[9.0, -0.5], [11.5, 1.75]])
    np.testing.assert_array_equal(steps[1]["cells"], [[9.5, 0.0]])
    d = r.to_dict()
    for key in ("saturation_radius", "distance_to_distributions", "dr_centre", "dr_kernel_length"):
        assert d[key] == SUPPORT_RESPONSE[key], key
    assert d["obstacles"][0]["support"] == SUPPORT_RESPONSE["obstacles"][0]["support"]
    bad = json.loads(json.dumps(SUPPORT_RESPONSE))
    bad["obstacles"][0]["support"][1]["box"] = [[9.0, -0.5]]
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.PlanResponse.from_dict(bad)
    assert e.value.field == "obstacles[0].support[1].box"


def test_drcmpc_report_support_gives_each_steps_support(model):
    p = drcmpc.Planner("drcmpc", model=model)
    r = p.plan(snapshot_request("drcmpc", obstacles=2, report_support=True))
    n = p.config.horizon
    assert len(r.support) == 2 and all(len(steps) == n for steps in r.support)
    for steps in r.support:
        for s in steps:
            assert s["samples"].shape[1] == 2 and s["samples"].shape[0] > 0
            assert s["weights"].shape[0] >= s["samples"].shape[0]
    assert r.saturation_radius.shape == (2, n) and r.distance_to_distributions.shape == (2, n)
    assert r.dr_centre in ("distribution", "embedding") and r.dr_kernel_length > 0
    p.reset_warm_start()
    assert p.plan(snapshot_request("drcmpc", obstacles=2)).support == [[], []]


def test_bad_request_dicts():
    p = drcmpc.Planner("nmpc")
    with pytest.raises(drcmpc.FieldError) as e:
        p.plan({"ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}, "obstacles": "none"})
    assert e.value.field == "obstacles"
    with pytest.raises(drcmpc.FieldError) as e:
        p.plan({1: 2})
    assert e.value.field == "request"
    with pytest.raises(drcmpc.FieldError):
        p.plan([1, 2])
    with pytest.raises(TypeError):
        p.plan({"ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}}, v_ref=3.0)


def test_too_many_obstacles_is_the_validation_message():
    p = drcmpc.Planner("nmpc", config={"max_obstacles": 1})
    with pytest.raises(drcmpc.FieldError) as e:
        p.plan(ego=EGO, obstacles=[OBSTACLE, OBSTACLE], obstacle_ids=["a", "b"])
    assert e.value.field == "obstacles"


def test_planner_construction_errors(model_path, tmp_path):
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.Planner("mpc")
    assert e.value.field == "kind"
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.Planner("drcmpc")
    assert e.value.field == "model"
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.Planner("nmpc", config={"horizon": -1})
    assert e.value.field == "horizon"
    with pytest.raises(ValueError) as e:
        drcmpc.Planner("cmpc", model=tmp_path / "missing.json")
    assert "missing.json" in str(e.value)
    with pytest.raises(TypeError):
        drcmpc.Planner("nmpc", config=3)
    # Paths and objects both work.
    assert drcmpc.Planner("cmpc", model=model_path).model.horizon == 8
    assert drcmpc.Planner("cmpc", model=str(model_path)).kind == "cmpc"


def test_planner_config_load(source_dir, tmp_path):
    c = drcmpc.PlannerConfig.load(source_dir / "config" / "planner.json")
    assert c.horizon == 8 and c.dt == 0.1 and c.d_safe == 0.5 and c.dr_support == "reachable"
    d = drcmpc.PlannerConfig()
    assert d.horizon == 8 and d.max_obstacles == 16
    assert drcmpc.PlannerConfig.from_dict({"horizon": 5}).horizon == 5
    assert drcmpc.Planner("nmpc", config={"horizon": 5}).plan(ego=EGO).controls.shape == (5, 2)
    bad = tmp_path / "bad.json"
    bad.write_text('{"alpha": 2}')
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.PlannerConfig.load(bad)
    assert e.value.field == "alpha"
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.PlannerConfig.from_dict({"horizn": 5})
    assert e.value.field == "horizn"
    with pytest.raises(ValueError):
        drcmpc.PlannerConfig.load(tmp_path / "none.json")


def test_solver_failure_is_a_status_not_an_exception():
    # One iteration cannot converge: the ladder ends in the braking plan.
    p = drcmpc.Planner("nmpc", config={"solver": {"max_iterations": 1}})
    r = p.plan(ego=EGO, obstacles=[OBSTACLE])
    assert r.status == "fallback" and not r.ok
    assert r.states.shape == (9, 4) and r.attempts[-1]["kind"] == "braking"
    assert r.fallback_cause == "not_converged"
    assert r.to_dict()["fallback_cause"] == "not_converged"
    solved = drcmpc.Planner("nmpc", config={"solver": {"max_cpu_time": 60}}).plan(
        ego=EGO, obstacles=[OBSTACLE])
    assert solved.status == "solved" and solved.fallback_cause is None
