"""drcmpc.Model, fixture_model and ModelStore: good and bad input, arrays, and reading a store
while another process publishes versions."""
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import drcmpc


def test_fixture_model_equals_the_cli_fixture(model_path):
    cli = drcmpc.Model.load(model_path)
    py = drcmpc.fixture_model()
    assert py.to_dict() == cli.to_dict()
    other = drcmpc.fixture_model(samples=5, seed=3, episodes=10)
    assert (other.samples == 5).all() and other.to_dict() != py.to_dict()
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.fixture_model(samples=0)
    assert e.value.field == "samples"


def test_model_arrays(model):
    n = model.horizon
    assert n == 8 and model.dt == 0.1 and model.output == "residual_cv"
    for a in (model.input_length_scales, model.output_length_scales, model.epsilon):
        assert a.dtype == np.float64 and a.shape == (n,)
    assert model.samples.dtype == np.int64 and (model.samples == 8).all()
    assert (model.input_length_scales > 0).all() and np.allclose(model.epsilon, 0.1)
    for i in (1, n):
        z, p = model.contexts(i), model.outputs(i)
        assert z.dtype == np.float64 and z.shape == (8, 2 * (i + 1))
        assert p.shape == (8, 2)
        d = model.to_dict()["steps"][i - 1]
        assert np.array_equal(z, np.array(d["Z"])) and np.array_equal(p, np.array(d["P"]))
    steps = model.steps
    assert [s["i"] for s in steps] == list(range(1, n + 1))
    for i, s in enumerate(steps, start=1):
        assert s["Z"].dtype == np.float64 and s["Z"].shape == (8, 2 * (i + 1))
        assert np.array_equal(s["P"], model.outputs(i)) and s["epsilon"] == model.epsilon[i - 1]
        assert s["input_length_scale"] == model.input_length_scales[i - 1]
    for bad in (0, n + 1):
        with pytest.raises(drcmpc.FieldError):
            model.contexts(bad)
    assert isinstance(model.metadata, dict)


def test_model_round_trip_and_bad_files(model, tmp_path):
    path = tmp_path / "m.json"
    model.save(path)
    assert drcmpc.Model.load(path).to_dict() == model.to_dict()
    d = model.to_dict()
    d["steps"][2]["output_length_scale"] = -1.0
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.Model.from_dict(d)
    assert e.value.field == "steps[2].output_length_scale"
    (tmp_path / "torn.json").write_text('{"format": ')
    with pytest.raises(ValueError):
        drcmpc.Model.load(tmp_path / "torn.json")
    with pytest.raises(ValueError) as e:
        drcmpc.Model.load(tmp_path / "absent.json")
    assert "absent.json" in str(e.value)


def test_store_publish_list_load_activate(model, tmp_path):
    store = drcmpc.ModelStore(tmp_path / "store")
    assert store.names() == [] and not store.has("m")
    assert store.publish("m", model) == 1
    assert store.publish("m", drcmpc.fixture_model(seed=9), activate=False) == 2
    assert store.names() == ["m"] and store.has("m")
    versions = store.versions("m")
    assert [v["version"] for v in versions] == [1, 2]
    assert [v["active"] for v in versions] == [True, False]
    assert store.active_version("m") == 1
    loaded = store.load("m")
    assert loaded.name == "m" and loaded.version == 1
    assert store.load("m", 2).version == 2
    store.activate("m", 2)
    assert store.active_version("m") == 2 and store.load("m").version == 2
    # A planner from a store model names it in its responses.
    r = drcmpc.Planner("cmpc", model=store.load("m")).plan(
        ego=[0, 0.5, 0, 10], obstacles=[[10, 0.5, 0, 1]])
    assert (r.model_name, r.model_version) == ("m", 2)


def test_store_errors(model, tmp_path):
    store = drcmpc.ModelStore(tmp_path / "store")
    with pytest.raises(drcmpc.FieldError) as e:
        store.load("nope")
    assert e.value.field == "name"
    with pytest.raises(drcmpc.FieldError) as e:
        store.publish("../evil", model)
    assert e.value.field == "name"
    store.publish("m", model)
    with pytest.raises(drcmpc.FieldError) as e:
        store.load("m", 7)
    assert e.value.field == "version"
    with pytest.raises(drcmpc.FieldError) as e:
        store.load("m", 0)
    assert e.value.field == "version"
    with pytest.raises(drcmpc.FieldError):
        store.activate("m", 3)
    (tmp_path / "file").write_text("x")
    with pytest.raises(OSError):
        drcmpc.ModelStore(tmp_path / "file")


PUBLISHER = r"""
import sys, drcmpc
store = drcmpc.ModelStore(sys.argv[1])
for seed in range(int(sys.argv[2])):
    store.publish("live", drcmpc.fixture_model(seed=100 + seed))
print("published", flush=True)
"""


def test_reading_a_store_while_another_process_publishes(tmp_path):
    root = tmp_path / "store"
    store = drcmpc.ModelStore(root)
    store.publish("live", drcmpc.fixture_model(seed=99))
    count = 40
    publisher = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(root), str(count)],
                                 stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    reads, seen = 0, set()
    last_active = 0
    try:
        while publisher.poll() is None or reads == 0:
            active = store.active_version("live")
            assert active >= last_active  # ACTIVE never moves back
            last_active = active
            m = store.load("live")  # never torn, never missing
            assert m.version >= active and m.horizon == 8
            versions = [v["version"] for v in store.versions("live")]
            assert versions == list(range(1, len(versions) + 1))
            seen.add(m.version)
            reads += 1
    finally:
        out, _ = publisher.communicate(timeout=120)
    assert publisher.returncode == 0 and "published" in out
    assert store.active_version("live") == count + 1
    assert [v["version"] for v in store.versions("live")] == list(range(1, count + 2))
    # The reader saw the store move while it read.
    assert reads > 5 and len(seen) > 1, (reads, seen)
    # Every version published is whole and loads with its own seed's content.
    assert store.load("live", 5).to_dict()["steps"] == drcmpc.fixture_model(seed=103).to_dict()["steps"]


def test_saving_into_a_missing_directory_is_an_error_naming_the_file(model, tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "m.json"
    with pytest.raises(Exception) as e:
        model.save(target)
    assert "m.json" in str(e.value) and not target.exists()
    with pytest.raises(TypeError):
        model.save(3)
