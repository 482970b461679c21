"""drcmpc.simulate and Episode: the CLI's episode bit for bit, array shapes, bad input."""
import json
import subprocess

import numpy as np
import pytest

import drcmpc


def _cli_log(drcmpc_bin, tmp_path, scenario, planner, behavior, steps, model_path=None,
             epsilon=None, seed=1):
    out = tmp_path / f"{planner}.jsonl"
    cmd = [drcmpc_bin, "simulate", "--scenario", str(scenario), "--planner", planner,
           "--behavior", behavior, "--steps", str(steps), "--seed", str(seed), "--out", str(out)]
    if model_path is not None:
        cmd += ["--model", str(model_path)]
    if epsilon is not None:
        cmd += ["--epsilon", str(epsilon)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return [json.loads(line) for line in out.read_text().splitlines() if line.strip()]


@pytest.mark.parametrize("planner", ["nmpc", "drcmpc"])
def test_simulate_equals_the_cli_episode(planner, drcmpc_bin, source_dir, model_path, tmp_path):
    scenario = source_dir / "config" / "scenarios" / "scenario1.json"
    model = None if planner == "nmpc" else model_path
    epsilon = 0.1 if planner == "drcmpc" else None
    records = _cli_log(drcmpc_bin, tmp_path, scenario, planner, "adversarial", 12, model, epsilon)
    e = drcmpc.simulate(scenario, planner, behavior="adversarial", seed=1, epsilon=epsilon,
                        steps=12, model=model)
    steps = [r for r in records if r["record"] == "step"]
    summary = records[-1]
    agents = records[0]["agents"]
    assert e.agent_ids == agents and e.steps == len(steps) == 12
    cli_states = np.array([[s["states"][a] for a in agents] for s in steps]
                          + [[summary["final_states"][a] for a in agents]])
    assert np.array_equal(e.states, cli_states)
    assert np.array_equal(e.controls, np.array([s["response"]["controls"][0] for s in steps]))
    assert e.statuses == [s["response"]["status"] for s in steps]
    assert list(e.iterations) == [s["response"]["iterations"] for s in steps]
    mine = e.summary
    for key in ("min_distance_m", "first_violation_t_s", "violation", "statuses", "final_states"):
        assert mine[key] == summary[key], key
    # The log written from Python is the CLI's, the measured times aside.
    py_records = e.records()
    assert len(py_records) == len(records)
    for a, b in zip(py_records[1:-1], steps):
        assert a["states"] == b["states"] and a["response"]["risk"] == b["response"]["risk"]


def test_episode_arrays(source_dir, model):
    scenario = source_dir / "config" / "scenarios" / "scenario2.json"
    e = drcmpc.simulate(scenario, drcmpc.Planner("cmpc", model=model), steps=5)
    k, a = 5, len(e.agent_ids)
    assert a == 3 and e.planner == "cmpc" and e.model_name == model.name
    assert e.t.dtype == np.float64 and e.t.shape == (k,)
    np.testing.assert_allclose(e.t, 0.1 * np.arange(k))
    assert e.states.dtype == np.float64 and e.states.shape == (k + 1, a, 4)
    assert e.controls.shape == (k, 2) and e.solve_ms.shape == (k,)
    assert e.iterations.dtype == np.int64 and e.iterations.shape == (k,)
    assert e.distance.shape == (k + 1, a - 1)
    d = np.hypot(*(e.states[:, 1:, :2] - e.states[:, :1, :2]).transpose(2, 0, 1))
    np.testing.assert_allclose(e.distance, d)
    assert len(e.statuses) == k
    r = e.response(0)
    assert isinstance(r, drcmpc.PlanResponse) and np.array_equal(r.controls[0], e.controls[0])
    assert e.request(-1)["planner"] == "cmpc"
    with pytest.raises(IndexError):
        e.response(k)
    assert "scenario2" in e.summary_text()


def test_simulate_from_a_scenario_dict_and_write_log(source_dir, tmp_path):
    scenario = json.loads((source_dir / "config" / "scenarios" / "scenario1.json").read_text())
    e = drcmpc.simulate(scenario, "constant_velocity", steps=3)
    assert e.planner == "constant_velocity" and e.steps == 3
    e.write_log(tmp_path / "log.jsonl")
    lines = (tmp_path / "log.jsonl").read_text().splitlines()
    assert json.loads(lines[0])["record"] == "header" and len(lines) == 5


def test_simulate_bad_input(source_dir, tmp_path):
    scenario = source_dir / "config" / "scenarios" / "scenario1.json"
    cases = [
        (dict(planner="mpc"), "planner"),
        (dict(behavior="angry"), "behavior"),
        (dict(epsilon=-1.0), "epsilon"),
        (dict(epsilon="big"), "epsilon"),
        (dict(steps=0), "steps"),
        (dict(seed=-1), "seed"),
        (dict(deadline=-1.0), "deadline"),
    ]
    for kwargs, field in cases:
        with pytest.raises(drcmpc.FieldError) as e:
            drcmpc.simulate(scenario, **kwargs)
        assert e.value.field == field, (kwargs, str(e.value))
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.simulate({"format": "drcmpc-scenario/1", "stepz": 3})
    assert e.value.field == "stepz"
    with pytest.raises(ValueError) as e:
        drcmpc.simulate(tmp_path / "nope.json")
    assert "nope.json" in str(e.value)
    with pytest.raises(ValueError):  # DRCMPC needs a model
        drcmpc.simulate(scenario, "drcmpc", steps=2)
    with pytest.raises(TypeError):
        drcmpc.simulate(scenario, drcmpc.Planner("nmpc"), config={})
    with pytest.raises(TypeError):
        drcmpc.simulate(scenario, 3)
