"""drcmpc.study.load: a study the CLI runs here, the committed paper study, and bad directories."""
import json
import subprocess

import numpy as np
import pytest

import drcmpc


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory, drcmpc_bin, source_dir):
    """Two NMPC runs of 6 steps (the nominal one and one randomised) against an adversarial
    obstacle."""
    work = tmp_path_factory.mktemp("study")
    config = {
        "format": "drcmpc-study/1",
        "name": "python-test",
        "seed": 3,
        "runs": 1,
        "steps": 6,
        "nominal_runs": True,
        "scenarios": [{"label": "I",
                       "file": str(source_dir / "config" / "scenarios" / "scenario1.json"),
                       "figure_behavior": "adversarial",
                       "randomize": {"obstacles": [{"px_m": {"uniform": [9, 11]}}]}}],
        "planners": ["nmpc"],
        "epsilons": [0.1],
        "behaviors": ["adversarial"],
        "model": {"fixture": {"samples": 8, "seed": 7}},
        "mmd": {"planners": ["nmpc"]},
    }
    (work / "study.config.json").write_text(json.dumps(config))
    out = work / "out"
    subprocess.run([drcmpc_bin, "study", "--config", str(work / "study.config.json"),
                    "--out", str(out), "--jobs", "1"], check=True, stdout=subprocess.DEVNULL)
    return out


def test_load_a_study(tiny_study):
    s = drcmpc.study.load(tiny_study)
    summary = json.loads((tiny_study / "summary.json").read_text())
    assert s.rows == summary["rows"] and len(s.rows) == 2
    assert s.manifest is not None and s.manifest["study"]["name"] == "python-test"
    assert sorted(s.runs) == sorted(s.keys)
    key = s.keys[0]
    assert s.row(key)["planner"] == "nmpc"
    records = s.episode(key)
    assert records[0]["record"] == "header" and records[-1]["record"] == "summary"
    paths = s.paths(key)
    assert list(paths) == ["ego", "obstacle-1"]
    for p in paths.values():
        assert p.dtype == np.float64 and p.shape == (7, 4)
    # The row's minimum distance is the log's.
    d = np.hypot(*(paths["obstacle-1"][:, :2] - paths["ego"][:, :2]).T)
    assert s.row(key)["min_distance_any_m"] == pytest.approx(d.min(), abs=1e-12)
    with pytest.raises(KeyError):
        s.episode("no-such-run")
    with pytest.raises(KeyError):
        s.row("no-such-run")


def test_load_the_committed_paper_study(source_dir):
    """Only summary.csv and mmd.csv are kept there: rows come typed from the CSV."""
    s = drcmpc.study.load(source_dir / "docs" / "results" / "paper-study")
    lines = (source_dir / "docs" / "results" / "paper-study" / "summary.csv").read_text().splitlines()
    assert len(s.rows) == len(lines) - 1 > 0 and s.runs == {} and s.manifest is None
    r = s.rows[0]
    assert isinstance(r["violation"], bool) and isinstance(r["steps"], int)
    assert isinstance(r["min_distance_any_m"], float) and isinstance(r["key"], str)
    assert r["scenario_label"] in ("I", "II") and isinstance(r["obs1_id"], str)
    assert s.mmd and {"n_a", "mmd2_biased", "planners"} <= set(s.mmd[0])
    planners = {row["planner"] for row in s.rows}
    assert planners == {"nmpc", "cmpc", "drcmpc"}


def test_data_frames_when_pandas_is_installed(tiny_study):
    s = drcmpc.study.load(tiny_study)
    try:
        import pandas  # noqa: F401  (optional)
    except ImportError:
        with pytest.raises(ImportError):
            s.rows_frame()
        return
    frame = s.rows_frame()
    assert len(frame) == len(s.rows) and "min_distance_any_m" in frame.columns


def test_bad_study_directories(tmp_path):
    with pytest.raises(FileNotFoundError):
        drcmpc.study.load(tmp_path / "absent")
    with pytest.raises(ValueError) as e:
        drcmpc.study.load(tmp_path)
    assert "summary" in str(e.value)
    (tmp_path / "summary.json").write_text("{not json")
    with pytest.raises(ValueError) as e:
        drcmpc.study.load(tmp_path)
    assert "summary.json" in str(e.value)
    (tmp_path / "summary.json").write_text('{"rows": 3}')
    with pytest.raises(ValueError) as e:
        drcmpc.study.load(tmp_path)
    assert "rows" in str(e.value)
