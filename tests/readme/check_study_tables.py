#!/usr/bin/env python3
"""Independent checks of the README's paper-study section against the study's raw rows.

  tests/readme/check_study_tables.py README.md SUMMARY.csv SCENARIO_DIR

scripts/readme-study-tables.py writes the violations tables from SUMMARY.csv and `drcmpc report`
writes the claims table; test readme.study_tables first checks that the README holds what they
print (a determinism check), then runs this, which recomputes what the README states from the
raw per-run rows and the scenario files, sharing no code with either:

  - the threshold the text names ("below sqrt(d_safe) = X m") is sqrt(d_safe_m2) of every
    scenario file the study ran;
  - every run's min_distance_any_m is the least of its obstacles' minimum distances, and its
    violation flag says whether that distance fell below the threshold;
  - every violations cell ("v/n, median m") of every table: v recounted from the distances (not
    the violation column), n the runs of that cell and the number of runs the text names, the
    median recomputed;
  - the claims table's verdicts of 1a and 2a (the nominal NMPC run violates), 3b (NMPC's Monte
    Carlo median within the stated band of the threshold in every scenario) and 6a (the
    calibrated radius: no violation in any neutral or cooperative cell, fewer than NMPC in every
    adversarial one), for each support the table has, from the rows.

Whatever the numbers are: the checks read the README's own text and tables, not today's values.
At least one cell and one claim must be checked, or the test fails (a rewritten README whose
tables or claims this cannot find would otherwise pass silently). Exit status 1 lists every
disagreement.
"""
import csv
import json
import math
import pathlib
import re
import statistics
import sys

BEGIN = "<!-- readme-study: violations (scripts/readme-study-tables.py) -->"
END = "<!-- /readme-study -->"
# A distance is a violation below sqrt(d_safe) by more than this [m] (core/sim/episode.h).
VIOLATION_TOLERANCE = 1e-6
LABELS = {"I": "scenario1", "II": "scenario2"}


class Checks:
    def __init__(self):
        self.failures, self.cells, self.claims = [], 0, 0

    def expect(self, ok, what):
        if not ok:
            self.failures.append(what)


def setting_of(title):
    """The study setting a table row's title names (the inverse of the tables' titles)."""
    t = title.strip()
    if t in ("NMPC", "CMPC"):
        return t.lower()
    if not t.startswith("DRCMPC"):
        raise ValueError("unknown planner title '%s'" % t)
    rest, s = t[len("DRCMPC"):], "drcmpc"
    if rest.startswith(" reachable"):
        s, rest = s + "-reach", rest[len(" reachable"):]
    m = re.fullmatch(r" eps (\S+)(?: \(model ([A-Za-z0-9_]+)\))?", rest)
    if not m:
        raise ValueError("unknown DRCMPC title '%s'" % t)
    s += "-emodel" if m.group(1) == "model" else "-e" + m.group(1)
    return s + ("-m" + m.group(2) if m.group(2) else "")


def distance(r):
    return float(r["min_distance_any_m"])


def violates(r, threshold):
    return distance(r) < threshold - VIOLATION_TOLERANCE


def check_rows(rows, threshold, c):
    for r in rows:
        if r["failed"] == "true":
            continue
        per_obstacle = [float(r[k]) for k in r if re.fullmatch(r"obs\d+_min_distance_m", k) and r[k]]
        c.expect(per_obstacle and abs(min(per_obstacle) - distance(r)) <= 1e-12,
                 "%s: min_distance_any_m %s is not the least obstacle distance %s"
                 % (r["key"], r["min_distance_any_m"], per_obstacle))
        if abs(distance(r) - threshold) > VIOLATION_TOLERANCE:  # on the threshold: either way
            c.expect((r["violation"] == "true") == violates(r, threshold),
                     "%s: violation=%s but its distance %.6f m is %s the threshold %.6f m"
                     % (r["key"], r["violation"], distance(r),
                        "below" if violates(r, threshold) else "above", threshold))


def monte_carlo(rows, scenario=None, setting=None, behavior=None):
    return [r for r in rows if r["nominal"] == "false" and r["failed"] == "false"
            and "-ns" not in r["setting"]
            and (scenario is None or r["scenario"] == scenario)
            and (setting is None or r["setting"] == setting)
            and (behavior is None or r["behavior"] == behavior)]


def check_violation_tables(block, rows, threshold, runs_in_text, c):
    scenario, behaviors = None, []
    for line in block.splitlines():
        cells = [x.strip() for x in line.strip().strip("|").split("|")]
        if not line.startswith("|") or cells[0].startswith("---"):
            continue
        m = re.fullmatch(r"Scenario (\S+)", cells[0])
        if m:
            scenario = LABELS.get(m.group(1))
            c.expect(scenario is not None, "table of an unknown scenario label '%s'" % m.group(1))
            behaviors = cells[1:-1]
            continue
        setting = setting_of(cells[0])
        for behavior, cell in zip(behaviors, cells[1:-1]):
            g = monte_carlo(rows, scenario, setting, behavior)
            where = "%s / %s / %s" % (scenario, cells[0], behavior)
            if cell == "-":
                c.expect(not g, "%s: the README has no runs, the summary has %d" % (where, len(g)))
                continue
            m = re.fullmatch(r"(\d+)/(\d+), ([0-9.]+) m", cell)
            c.expect(m is not None, "%s: cell '%s' is not 'v/n, median m'" % (where, cell))
            if not m:
                continue
            v, n, med = int(m.group(1)), int(m.group(2)), float(m.group(3))
            c.cells += 1
            c.expect(n == len(g), "%s: %d runs in the README, %d in the summary" % (where, n, len(g)))
            c.expect(runs_in_text is None or n == runs_in_text,
                     "%s: %d runs, the text says out of %s" % (where, n, runs_in_text))
            recounted = sum(violates(r, threshold) for r in g)
            c.expect(v == recounted, "%s: README says %d violations, the distances give %d"
                     % (where, v, recounted))
            if g:
                actual = statistics.median(distance(r) for r in g)
                c.expect(abs(actual - med) <= 0.0005 + 1e-9, "%s: README median %.3f m, the runs' %.6f m"
                         % (where, med, actual))


def claims_rows(readme):
    """The claims table's rows: (id, support or None, evidence, verdict)."""
    out = []
    for line in readme.splitlines():
        m = re.fullmatch(r"\| (\d+[a-z]?)(?: \[(\w+)\])? \| (.*) \| (.*) \| (holds|does not hold|not evaluated) \|",
                         line.strip())
        if m:
            out.append((m.group(1), m.group(2), m.group(4), m.group(5)))
    return out


def calibrated_setting(support):
    return "drcmpc-reach-emodel" if support == "reachable" else "drcmpc-emodel"


def check_claims(readme, rows, threshold, c):
    for cid, support, evidence, verdict in claims_rows(readme):
        where = "claim %s%s" % (cid, " [%s]" % support if support else "")
        if cid in ("1a", "2a"):
            scenario = "scenario1" if cid == "1a" else "scenario2"
            m = re.search(r"NMPC (?:min distance|closest obstacle) ([0-9.]+) m.*behaviour (\w+)", evidence)
            c.expect(m is not None, "%s: no NMPC distance and behaviour in '%s'" % (where, evidence))
            if not m:
                continue
            nominal = [r for r in rows if r["nominal"] == "true" and r["scenario"] == scenario
                       and r["setting"] == "nmpc" and r["behavior"] == m.group(2) and r["failed"] == "false"]
            c.expect(len(nominal) == 1, "%s: %d nominal NMPC runs" % (where, len(nominal)))
            if len(nominal) != 1:
                continue
            c.claims += 1
            c.expect(abs(distance(nominal[0]) - float(m.group(1))) <= 0.0005 + 1e-9,
                     "%s: README %s m, the run %.6f m" % (where, m.group(1), distance(nominal[0])))
            want = "holds" if violates(nominal[0], threshold) else "does not hold"
            c.expect(verdict == want, "%s: README '%s', recomputed '%s'" % (where, verdict, want))
        elif cid == "3b":
            band = re.search(r"band \+-([0-9.]+)", evidence)
            c.expect(band is not None, "%s: no band in '%s'" % (where, evidence))
            if not band:
                continue
            all_within, groups = True, 0
            for label, scenario in LABELS.items():
                g = monte_carlo(rows, scenario, "nmpc")
                if not g:
                    continue
                groups += 1
                med = statistics.median(distance(r) for r in g)
                all_within = all_within and abs(med - threshold) <= float(band.group(1))
                m = re.search(r"(?:^|; )%s: median ([0-9.]+) m .*?(\d+) of (\d+) runs violate" % label, evidence)
                c.expect(m is not None, "%s: no evidence for scenario %s in '%s'" % (where, label, evidence))
                if m:
                    c.expect(abs(med - float(m.group(1))) <= 0.0005 + 1e-9,
                             "%s: scenario %s median %s m, the runs' %.6f m" % (where, label, m.group(1), med))
                    c.expect((int(m.group(2)), int(m.group(3))) == (sum(violates(r, threshold) for r in g), len(g)),
                             "%s: scenario %s '%s of %s runs violate' disagrees with the distances"
                             % (where, label, m.group(2), m.group(3)))
            if groups:
                c.claims += 1
                want = "holds" if all_within else "does not hold"
                c.expect(verdict == want, "%s: README '%s', recomputed '%s'" % (where, verdict, want))
        elif cid == "6a":
            calibrated = calibrated_setting(support)
            cells = ok = 0
            for scenario in LABELS.values():
                for behavior in ("neutral", "cooperative", "adversarial"):
                    dr = monte_carlo(rows, scenario, calibrated, behavior)
                    nm = monte_carlo(rows, scenario, "nmpc", behavior)
                    if not dr:
                        continue
                    cells += 1
                    v_dr = sum(violates(r, threshold) for r in dr)
                    v_nm = sum(violates(r, threshold) for r in nm)
                    ok += (len(nm) > 0 and v_dr < v_nm) if behavior == "adversarial" else v_dr == 0
            if cells:
                c.claims += 1
                m = re.match(r"(\d+) of (\d+) cells", evidence)
                c.expect(m is not None and (int(m.group(1)), int(m.group(2))) == (ok, cells),
                         "%s: README '%s', recomputed %d of %d cells" % (where, evidence[:20], ok, cells))
                want = "holds" if ok == cells else "does not hold"
                c.expect(verdict == want, "%s: README '%s', recomputed '%s'" % (where, verdict, want))


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    readme = pathlib.Path(argv[0]).read_text()
    with open(argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    scenario_dir = pathlib.Path(argv[2])
    c = Checks()
    if BEGIN not in readme or END not in readme:
        print("check_study_tables: %s has no block %s ... %s" % (argv[0], BEGIN, END), file=sys.stderr)
        return 1
    head, rest = readme.split(BEGIN, 1)
    block = rest.split(END, 1)[0]
    text = head[-2000:]  # the paragraph that introduces the tables
    m = re.search(r"below sqrt\(d_safe\) = ([0-9.]+) m", text)
    if not m:
        print("check_study_tables: the text before the tables names no threshold "
              "('below sqrt(d_safe) = X m')", file=sys.stderr)
        return 1
    stated = float(m.group(1))
    thresholds = set()
    for name in sorted({r["scenario"] for r in rows}):
        path = scenario_dir / (name + ".json")
        d_safe = json.loads(path.read_text())["d_safe_m2"]
        thresholds.add(math.sqrt(d_safe))
        c.expect(abs(math.sqrt(d_safe) - stated) <= 0.0005 + 1e-9,
                 "the README's threshold %.3f m is not sqrt(d_safe) = %.6f m of %s" % (stated, math.sqrt(d_safe), path))
    if len(thresholds) != 1:
        print("check_study_tables: the scenarios have different thresholds %s" % sorted(thresholds), file=sys.stderr)
        return 1
    threshold = thresholds.pop()
    runs = re.search(r"out of (\d+) runs", text)
    check_rows(rows, threshold, c)
    check_violation_tables(block, rows, threshold, int(runs.group(1)) if runs else None, c)
    check_claims(readme, rows, threshold, c)
    c.expect(c.cells > 0, "no violations cell of the README was checked")
    c.expect(c.claims > 0, "no claim of the README's claims table was recomputed")
    for f in c.failures:
        print("check_study_tables: " + f, file=sys.stderr)
    if c.failures:
        return 1
    print("check_study_tables: %d runs, %d table cells and %d claim verdicts agree with the raw rows "
          "(threshold %.3f m)" % (len(rows), c.cells, c.claims, threshold))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
