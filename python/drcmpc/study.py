"""Reading a study directory (docs/study.md, "Outputs") into records, and data frames.

    s = drcmpc.study.load("out/smoke")
    s.rows            # one dict per run (summary.json's rows, or summary.csv's when only it exists)
    s.mmd             # the MMD table (mmd.csv), one dict per row
    s.episode(key)    # that run's episode log records (runs/<key>.jsonl)
    s.rows_frame()    # pandas.DataFrame of summary.csv (pandas is optional: ImportError without)

Pure Python (csv, json); nothing here runs a solver.
"""
from __future__ import annotations

import csv
import json
import os
import pathlib
from typing import Any, Dict, List, Optional, Union

import numpy as np

__all__ = ["Study", "load"]

# summary.csv and mmd.csv columns that hold text even when they look like numbers.
_TEXT_COLUMNS = {
    "key", "scenario_label", "scenario", "setting", "planner", "behavior", "error",
    "behavior_a", "behavior_b", "planners",
}


def _typed(column: str, text: str) -> Any:
    """A CSV cell as Python: '' -> None, true/false -> bool, numbers -> int or float."""
    if column in _TEXT_COLUMNS or column.endswith("_id"):
        return text
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _read_csv(path: pathlib.Path) -> List[Dict[str, Any]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None:
            raise ValueError(f"{path}: empty CSV file (no header)")
        return [{k: _typed(k, v if v is not None else "") for k, v in row.items()} for row in reader]


def _read_json(path: pathlib.Path) -> Any:
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not valid JSON: {e}") from None


class Study:
    """A study directory as written by `drcmpc study` (read once, when loaded)."""

    def __init__(self, directory: pathlib.Path) -> None:
        self.directory = directory
        manifest = directory / "study.json"
        #: The manifest (format, "study": the configuration with scenarios inline, the models),
        #: or None when absent.
        self.manifest: Optional[Dict[str, Any]] = _read_json(manifest) if manifest.exists() else None
        summary_json = directory / "summary.json"
        summary_csv = directory / "summary.csv"
        #: summary.json as a whole (format, study, complete, rows), or None when absent.
        self.summary: Optional[Dict[str, Any]] = None
        if summary_json.exists():
            self.summary = _read_json(summary_json)
            if not isinstance(self.summary, dict) or not isinstance(self.summary.get("rows"), list):
                raise ValueError(f"{summary_json}: rows: must be a list of run records")
            #: One dict per run, sorted by key (docs/study.md lists the fields).
            self.rows: List[Dict[str, Any]] = self.summary["rows"]
        elif summary_csv.exists():
            self.rows = _read_csv(summary_csv)
        else:
            raise ValueError(f"{directory}: summary.json or summary.csv: missing "
                             "(not a study directory, or the study has not finished a run)")
        mmd = directory / "mmd.csv"
        #: The MMD table (mmd.csv), [] when the study has not written it.
        self.mmd: List[Dict[str, Any]] = _read_csv(mmd) if mmd.exists() else []
        runs = directory / "runs"
        #: Run key -> its episode log (runs/<key>.jsonl); {} when the logs are not kept.
        self.runs: Dict[str, pathlib.Path] = (
            {p.name[: -len(".jsonl")]: p for p in sorted(runs.glob("*.jsonl"))}
            if runs.is_dir() else {})

    @property
    def keys(self) -> List[str]:
        """The runs' keys, in the rows' order."""
        return [str(r["key"]) for r in self.rows]

    def row(self, key: str) -> Dict[str, Any]:
        """The row of the run `key` (KeyError if there is none)."""
        for r in self.rows:
            if r.get("key") == key:
                return r
        raise KeyError(key)

    def episode(self, key: str) -> List[Dict[str, Any]]:
        """The episode log records (header, steps, summary) of the run `key`."""
        if key not in self.runs:
            raise KeyError(f"{key}: no episode log in {self.directory / 'runs'}")
        records = []
        with open(self.runs[key]) as f:
            lines = f.read().split("\n")
        for n, line in enumerate(lines):
            if not line.strip():
                continue
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                if n == len(lines) - 1:  # a torn last line (a writer killed mid-line)
                    break
                raise ValueError(f"{self.runs[key]}: line {n + 1}: not valid JSON") from None
        return records

    def paths(self, key: str) -> Dict[str, np.ndarray]:
        """Agent id -> (K+1, 4) float64 states [px, py, theta, v] of the run `key`."""
        records = self.episode(key)
        header = next((r for r in records if r.get("record") == "header"), None)
        if header is None:
            raise ValueError(f"{self.runs[key]}: no header record")
        agents = header["agents"]
        rows: Dict[str, list] = {a: [] for a in agents}
        for r in records:
            if r.get("record") == "step":
                for a in agents:
                    rows[a].append(r["states"][a])
            elif r.get("record") == "summary" and "final_states" in r:
                for a in agents:
                    rows[a].append(r["final_states"][a])
        return {a: np.asarray(v, dtype=np.float64).reshape(-1, 4) for a, v in rows.items()}

    def rows_frame(self):
        """The rows as a pandas.DataFrame (summary.csv's flat columns when it exists)."""
        import pandas  # optional dependency: ImportError says so

        csv_path = self.directory / "summary.csv"
        if csv_path.exists():
            return pandas.read_csv(csv_path)
        return pandas.DataFrame(self.rows)

    def mmd_frame(self):
        """The MMD table as a pandas.DataFrame."""
        import pandas

        return pandas.DataFrame(self.mmd)

    def __repr__(self) -> str:
        return f"<drcmpc.study.Study '{self.directory}': {len(self.rows)} runs>"


def load(directory: Union[str, os.PathLike]) -> Study:
    """Reads the study directory (summary, MMD table, manifest; logs on demand)."""
    path = pathlib.Path(directory)
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: no such study directory")
    return Study(path)
