"""Shared fixtures of the Python module's tests: the CLI, the source tree and a fixture model.

The environment comes from ctest (tests/python/CMakeLists.txt): PYTHONPATH holds the build
tree's package, DRCMPC_BIN the `drcmpc` command of the same build, DRCMPC_SOURCE_DIR the
source tree and DRCMPC_BUILD_DIR the build tree. A missing one is an error, never a skip.
"""
import json
import os
import pathlib
import subprocess

import pytest


def _env(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set: run these tests through ctest (tests/python/)")
    return value


@pytest.fixture(scope="session")
def drcmpc_bin():
    path = _env("DRCMPC_BIN")
    assert os.access(path, os.X_OK), f"DRCMPC_BIN={path} is not an executable"
    return path


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(_env("DRCMPC_SOURCE_DIR"))


@pytest.fixture(scope="session")
def build_dir():
    return pathlib.Path(_env("DRCMPC_BUILD_DIR"))


@pytest.fixture(scope="session")
def model_path(tmp_path_factory, drcmpc_bin):
    """The fixture model, written by the CLI (the model both sides of a comparison load)."""
    path = tmp_path_factory.mktemp("model") / "model.json"
    subprocess.run([drcmpc_bin, "fixture-model", "--out", str(path)], check=True,
                   stdout=subprocess.DEVNULL)
    return path


@pytest.fixture(scope="session")
def model(model_path):
    import drcmpc

    return drcmpc.Model.load(model_path)


def cli_plan(drcmpc_bin, request, tmp_path, model_path=None, config_path=None):
    """`drcmpc plan` of one request: (exit code, the printed JSON response)."""
    req = tmp_path / "request.json"
    req.write_text(json.dumps(request))
    cmd = [drcmpc_bin, "plan"]
    if model_path is not None:
        cmd += ["--model", str(model_path)]
    if config_path is not None:
        cmd += ["--config", str(config_path)]
    cmd.append(str(req))
    done = subprocess.run(cmd, capture_output=True, text=True)
    return done.returncode, json.loads(done.stdout)


def snapshot_request(planner, obstacles=1, **extra):
    """The Scenario I snapshot (ego (0, 0.5, 0, 10)) with 0..4 obstacles ahead."""
    layout = [(10.0, 0.5, 0.0, 1.0), (18.0, 1.5, 0.0, 2.0), (25.0, 0.5, 0.0, 0.5),
              (6.0, 1.6, 0.0, 3.0)]
    request = {
        "request_id": f"{planner}-{obstacles}",
        "planner": planner,
        "ego": {"px": 0.0, "py": 0.5, "theta": 0.0, "v": 10.0},
        "u_prev": {"a": 0.0, "delta": 0.0},
        "obstacles": [{"id": f"obstacle-{k + 1}", "px": x, "py": y, "theta": th, "v": v}
                      for k, (x, y, th, v) in enumerate(layout[:obstacles])],
        "v_ref": 15.0,
    }
    if planner == "drcmpc":
        request["epsilon"] = 0.1
    request.update(extra)
    return request
