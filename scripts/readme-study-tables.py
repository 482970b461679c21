#!/usr/bin/env python3
"""The README's violations tables of the paper study, from the committed study summary.

  scripts/readme-study-tables.py [SUMMARY.csv]                  prints the block
  scripts/readme-study-tables.py --check README.md [SUMMARY.csv]  exit 1 (with a diff) when the
                                                                  block between the markers differs
  scripts/readme-study-tables.py --write README.md [SUMMARY.csv]  replaces that block

SUMMARY.csv defaults to docs/results/paper-study/summary.csv (written by `drcmpc study`). Per
scenario, planner setting and behaviour: violations out of the Monte Carlo runs and the median of
the runs' minimum distance to the closest obstacle; per setting, the share of fallback steps over
all its Monte Carlo runs of that scenario. The N_s sweep and the nominal runs are left out.
"""
import csv
import difflib
import pathlib
import re
import statistics
import sys

BEGIN = "<!-- readme-study: violations (scripts/readme-study-tables.py) -->"
END = "<!-- /readme-study -->"
BEHAVIOURS = ["neutral", "cooperative", "adversarial"]


def parse(setting):
    """(support reachable?, epsilon or None for the model's, model label or "") of a DRCMPC
    setting: drcmpc[-reach]-e<epsilon|model>[-m<model label>] (docs/study.md)."""
    m = re.fullmatch(r"drcmpc(-reach)?-e(model|[0-9.]+)(?:-m([A-Za-z0-9_]+))?", setting)
    if not m:
        raise ValueError("not a DRCMPC setting of the study: " + setting)
    return bool(m.group(1)), None if m.group(2) == "model" else float(m.group(2)), m.group(3) or ""


def title(setting):
    if setting == "nmpc":
        return "NMPC"
    if setting == "cmpc":
        return "CMPC"
    reach, eps, model = parse(setting)
    name = "DRCMPC" + (" reachable" if reach else "")
    name += " eps model" if eps is None else " eps %g" % eps
    return name + (" (model %s)" % model if model else "")


def block(rows):
    mc = [r for r in rows if r["nominal"] == "false" and "-ns" not in r["setting"]
          and r["failed"] == "false"]
    out = []
    for label in sorted({r["scenario_label"] for r in mc}, key=lambda s: (len(s), s)):
        settings = []
        for r in mc:
            if r["scenario_label"] == label and r["setting"] not in settings:
                settings.append(r["setting"])
        order = {"nmpc": 0, "cmpc": 1}
        def key(s):
            if s in order:
                return (order[s], False, "", False, 0.0)
            reach, eps, model = parse(s)
            return (2, reach, model, eps is None, eps or 0.0)
        settings.sort(key=key)
        if out:
            out.append("")
        out.append("| Scenario %s | %s | fallback steps |" % (label, " | ".join(BEHAVIOURS)))
        out.append("| --- | --- | --- | --- | --- |")
        for s in settings:
            cells, fallback, steps = [], 0, 0
            for b in BEHAVIOURS:
                g = [r for r in mc if r["scenario_label"] == label and r["setting"] == s
                     and r["behavior"] == b]
                fallback += sum(int(r["status_fallback"]) for r in g)
                steps += sum(int(r["steps"]) for r in g)
                if not g:
                    cells.append("-")
                    continue
                viol = sum(r["violation"] == "true" for r in g)
                med = statistics.median(float(r["min_distance_any_m"]) for r in g)
                cells.append("%d/%d, %.3f m" % (viol, len(g), med))
            share = 100.0 * fallback / steps if steps else 0.0
            out.append("| %s | %s | %.2f%% |" % (title(s), " | ".join(cells), share))
    return "\n".join(out)


def main(argv):
    mode, target = "print", None
    if argv and argv[0] in ("--check", "--write"):
        if len(argv) < 2:
            print("usage: %s [--check|--write README.md] [SUMMARY.csv]" % sys.argv[0], file=sys.stderr)
            return 2
        mode, target, argv = argv[0][2:], pathlib.Path(argv[1]), argv[2:]
    root = pathlib.Path(__file__).resolve().parent.parent
    summary = pathlib.Path(argv[0]) if argv else root / "docs/results/paper-study/summary.csv"
    with open(summary, newline="") as f:
        text = block(list(csv.DictReader(f)))
    if mode == "print":
        print(text)
        return 0
    readme = target.read_text()
    if BEGIN not in readme or END not in readme:
        print("%s has no block %s ... %s" % (target, BEGIN, END), file=sys.stderr)
        return 2
    head, rest = readme.split(BEGIN, 1)
    old, tail = rest.split(END, 1)
    new = "\n" + text + "\n"
    if mode == "write":
        target.write_text(head + BEGIN + new + END + tail)
        return 0
    if old != new:
        sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                                   str(target), "scripts/readme-study-tables.py"))
        return 1
    print("the README's study tables match %s" % summary)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
