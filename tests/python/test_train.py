"""drcmpc.train: the CLI's model bit for bit, progress, and bad input."""
import os
import subprocess

import pytest

import drcmpc


@pytest.fixture()
def pinned_time(monkeypatch):
    # The model's creation time comes from SOURCE_DATE_EPOCH when set: pinned, two trainings of
    # one configuration write the same model file.
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")


def test_train_equals_the_cli_and_reports_progress(pinned_time, drcmpc_bin, source_dir, tmp_path):
    config = source_dir / "config" / "train" / "smoke.json"
    subprocess.run([drcmpc_bin, "train", "--config", str(config), "--store", str(tmp_path / "cli"),
                    "--threads", "2"], check=True, stdout=subprocess.DEVNULL,
                   env=dict(os.environ))
    calls = []
    out = drcmpc.train(config, tmp_path / "py", progress=lambda f, s: calls.append((f, s)),
                       threads=2)
    assert out["name"] == "smoke" and out["version"] == 1
    assert isinstance(out["model"], drcmpc.Model) and len(out["report"]) == 8
    assert out["episodes"] >= 12 and out["fit_seconds"] >= 0
    store = drcmpc.ModelStore(tmp_path / "py")
    assert store.active_version("smoke") == 1
    cli = drcmpc.ModelStore(tmp_path / "cli").load("smoke")
    assert store.load("smoke").to_dict() == cli.to_dict()
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    stages = {s for _, s in calls}
    assert {"generating data", "fitting", "published"} <= stages
    # A second training of the same name is the next version.
    again = drcmpc.train(config, store, name="smoke", threads=2)
    assert again["version"] == 2 and store.active_version("smoke") == 2


def test_a_raising_progress_callback_aborts_before_publishing(source_dir, tmp_path):
    config = source_dir / "config" / "train" / "smoke.json"

    def progress(fraction, stage):
        if stage == "fitting":
            raise KeyboardInterrupt("stop")

    with pytest.raises(KeyboardInterrupt):
        drcmpc.train(config, tmp_path / "s", progress=progress, threads=2)
    assert drcmpc.ModelStore(tmp_path / "s").names() == []


def test_planning_from_the_progress_callback_is_refused_not_a_deadlock(source_dir, tmp_path):
    # train() holds the solver for the whole job: a plan from its callback would wait for itself.
    config = source_dir / "config" / "train" / "smoke.json"
    planner = drcmpc.Planner("nmpc", config={"solver": {"max_cpu_time": 60}})
    seen = []

    def progress(fraction, stage):
        if stage == "fitting" and not seen:
            try:
                planner.plan(ego=[0.0, 0.5, 0.0, 10.0])
            except RuntimeError as e:
                seen.append(str(e))
                raise

    with pytest.raises(RuntimeError):
        drcmpc.train(config, tmp_path / "s", progress=progress, threads=2)
    assert seen and "progress callback" in seen[0]
    assert drcmpc.ModelStore(tmp_path / "s").names() == []
    # Outside the callback the planner works as before.
    assert planner.plan(ego=[0.0, 0.5, 0.0, 10.0]).status == "solved"


def test_train_bad_input(source_dir, tmp_path):
    config = source_dir / "config" / "train" / "smoke.json"
    with pytest.raises(ValueError) as e:
        drcmpc.train(tmp_path / "none.json", tmp_path / "s")
    assert "none.json" in str(e.value)
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.train(config, tmp_path / "s", name="../x")
    assert e.value.field == "name"
    with pytest.raises(drcmpc.FieldError) as e:
        drcmpc.train(config, tmp_path / "s", threads=0)
    assert e.value.field == "threads"
    with pytest.raises(TypeError):
        drcmpc.train(config, tmp_path / "s", progress=3)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "drcmpc-train/1", "episodes": 3}')
    with pytest.raises(drcmpc.FieldError):
        drcmpc.train(bad, tmp_path / "s")
    assert drcmpc.ModelStore(tmp_path / "s").names() == []
