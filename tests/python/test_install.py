"""The Python twin of tests/install/embed_test.sh: `cmake --install` into a temporary prefix, then
a fresh interpreter that sees only the prefix imports drcmpc and plans the Scenario I snapshot."""
import os
import pathlib
import subprocess
import sys
import sysconfig

import pytest

PLAN = r"""
import sys, drcmpc
print(drcmpc.__file__)
print("drcmpc " + drcmpc.__version__)
planner = drcmpc.Planner("drcmpc", model=sys.argv[1])
r = planner.plan(ego=[0.0, 0.5, 0.0, 10.0], obstacles=[[10.0, 0.5, 0.0, 1.0]], v_ref=15.0,
                 epsilon=0.1)
assert r.status in ("solved", "solved_soft"), r.status
assert r.states.shape == (9, 4) and r.controls.shape == (8, 2), (r.states.shape, r.controls.shape)
assert r.risk.shape == (1, 8) and (r.risk <= 1e-6).all(), r.risk
print(r.status, r.iterations)
"""


@pytest.fixture(scope="module")
def prefix(tmp_path_factory, build_dir):
    prefix = tmp_path_factory.mktemp("install") / "prefix"
    done = subprocess.run(["cmake", "--install", str(build_dir), "--prefix", str(prefix)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return prefix


def _site(prefix):
    v = sys.version_info
    return prefix / "lib" / f"python{v.major}.{v.minor}" / "dist-packages"


def _env(site):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)  # the prefix alone: never the build or source tree
    return env


def test_the_package_is_installed_with_its_stubs(prefix):
    package = _site(prefix) / "drcmpc"
    for name in ("__init__.py", "__init__.pyi", "study.py", "study.pyi", "py.typed"):
        assert (package / name).is_file(), name
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    assert (package / f"_drcmpc{suffix}").is_file(), sorted(p.name for p in package.iterdir())


def test_a_fresh_interpreter_imports_it_from_the_prefix_and_plans(prefix, drcmpc_bin, tmp_path):
    model = tmp_path / "model.json"
    subprocess.run([drcmpc_bin, "fixture-model", "--out", str(model)], check=True,
                   stdout=subprocess.DEVNULL)
    done = subprocess.run([sys.executable, "-c", PLAN, str(model)], capture_output=True,
                          text=True, env=_env(_site(prefix)), cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    lines = done.stdout.splitlines()
    assert pathlib.Path(lines[0]).resolve().is_relative_to(prefix.resolve()), lines[0]
    cli_version = subprocess.run([drcmpc_bin, "--version"], capture_output=True, text=True,
                                 check=True).stdout.strip()
    assert lines[1] == cli_version
    assert lines[2].split()[0] in ("solved", "solved_soft")
    # A missing model file is a clear error naming it, not a crash.
    done = subprocess.run([sys.executable, "-c", PLAN, str(tmp_path / "no-such-model.json")],
                          capture_output=True, text=True, env=_env(_site(prefix)), cwd=tmp_path)
    assert done.returncode == 1 and "no-such-model.json" in done.stderr, done.stderr
    assert "Error" in done.stderr and "Segmentation" not in done.stderr


def test_the_python_component_installs_the_package_alone(build_dir, tmp_path):
    prefix = tmp_path / "prefix"
    done = subprocess.run(["cmake", "--install", str(build_dir), "--prefix", str(prefix),
                           "--component", "python"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    installed = sorted(str(p.relative_to(prefix)) for p in prefix.rglob("*") if p.is_file())
    package = _site(prefix).relative_to(prefix) / "drcmpc"
    assert installed and all(pathlib.Path(f).parent == package for f in installed), installed
    done = subprocess.run([sys.executable, "-c", "import drcmpc; print(drcmpc.__file__)"],
                          capture_output=True, text=True, env=_env(_site(prefix)), cwd=tmp_path)
    assert done.returncode == 0 and str(prefix) in done.stdout, done.stdout + done.stderr
