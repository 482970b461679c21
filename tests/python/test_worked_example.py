"""The worked example of docs/python.md runs and draws its figure; the docs name the script that
regenerates the committed figure."""
import re
import subprocess
import sys

PNG = b"\x89PNG\r\n\x1a\n"
SCRIPT = "examples/python/scenario1.py"
FIGURE = "docs/images/python-scenario1.png"


def test_the_docs_name_the_script_and_the_committed_figure(source_dir):
    doc = (source_dir / "docs" / "python.md").read_text()
    assert SCRIPT in doc and FIGURE in doc
    assert (source_dir / SCRIPT).is_file()
    figure = source_dir / FIGURE
    assert figure.read_bytes()[:8] == PNG and figure.stat().st_size > 10_000
    # The README's section points Python users here.
    readme = (source_dir / "README.md").read_text()
    assert "## From ROS 2, another DDS, your own CMake project, or Python" in readme
    assert "docs/python.md" in readme


def test_the_worked_example_runs_and_produces_its_figure(source_dir, tmp_path):
    out = tmp_path / "figure.png"
    done = subprocess.run([sys.executable, str(source_dir / SCRIPT), "--out", str(out)],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert out.read_bytes()[:8] == PNG and out.stat().st_size > 10_000
    text = done.stdout
    for kind in ("nmpc", "cmpc", "drcmpc"):
        assert re.search(rf"^{kind}\s+(solved|solved_soft)\s", text, re.M), text
    # Both closed-loop episodes are reported with their minimum distance.
    for kind in ("nmpc", "drcmpc"):
        assert re.search(rf"^{kind}\s+\d+\.\d+\s+(True|False)", text, re.M), text
