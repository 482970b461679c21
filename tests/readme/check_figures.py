#!/usr/bin/env python3
"""Independent checks of the README's Scenario I block against the episodes behind it.

  tests/readme/check_figures.py README.md LOG_DIR SCENARIO.json

LOG_DIR holds the nine episode logs scripts/readme-figures.sh --logs kept (PLANNER-BEHAVIOUR.jsonl).
The script prints the block from each log's summary record; test readme.figures first checks that
the README holds what it prints (a determinism check), then runs this, which recomputes what the
block states from the logs' step records (sharing no code with the script or the simulator):

  - the threshold the text names ("threshold X") is sqrt(d_safe_m2) of the scenario file, and
    each log's header has that d_safe;
  - every table cell is the least ego-obstacle distance over the episode's recorded states
    (every step and the final states), recomputed from the positions;
  - each summary's violation flag and minimum distances agree with those states;
  - "S of the P plans ... were `solved`" recounted from the step records' statuses;
  - "DRCMPC keeps the largest margin in L of the 3 rows" recounted from the table's own numbers.

Exit status 1 lists every disagreement.
"""
import json
import math
import pathlib
import re
import sys

BEGIN = "<!-- readme-figures: scenario1 (scripts/readme-figures.sh) -->"
END = "<!-- /readme-figures -->"
PLANNERS = ["nmpc", "cmpc", "drcmpc"]
VIOLATION_TOLERANCE = 1e-6  # [m], core/sim/episode.h


def least_distance(states):
    """The least distance from the ego to any other agent in one {agent: [px, py, ...]} record."""
    ego = states["ego"]
    return min(math.hypot(s[0] - ego[0], s[1] - ego[1]) for a, s in states.items() if a != "ego")


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    readme = pathlib.Path(argv[0]).read_text()
    logs = pathlib.Path(argv[1])
    d_safe = json.loads(pathlib.Path(argv[2]).read_text())["d_safe_m2"]
    threshold = math.sqrt(d_safe)
    failures = []

    def expect(ok, what):
        if not ok:
            failures.append(what)

    if BEGIN not in readme or END not in readme:
        print("check_figures: %s has no block %s ... %s" % (argv[0], BEGIN, END), file=sys.stderr)
        return 1
    head, rest = readme.split(BEGIN, 1)
    block = rest.split(END, 1)[0]
    m = re.search(r"threshold ([0-9.]+)", head[-1000:])
    expect(m is not None, "the text before the block names no threshold ('threshold X')")
    if m:
        expect(abs(float(m.group(1)) - threshold) <= 0.0005 + 1e-9,
               "the README's threshold %s is not sqrt(d_safe) = %.6f m" % (m.group(1), threshold))

    table, plans, solved = {}, 0, 0
    for line in block.splitlines():
        cells = [x.strip() for x in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] in ("neutral", "cooperative", "adversarial"):
            table[cells[0]] = [float(x) for x in cells[1:]]
    expect(len(table) == 3, "the block has %d behaviour rows, not 3" % len(table))
    for behavior, row in table.items():
        expect(len(row) == len(PLANNERS), "%s: %d numbers, not %d" % (behavior, len(row), len(PLANNERS)))
        for planner, cell in zip(PLANNERS, row):
            path = logs / ("%s-%s.jsonl" % (planner, behavior))
            records = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
            header, steps, summary = records[0], records[1:-1], records[-1]
            where = "%s / %s" % (planner, behavior)
            expect(header.get("d_safe_m2") == d_safe, "%s: the log's d_safe %s is not the scenario's %s"
                   % (where, header.get("d_safe_m2"), d_safe))
            expect(len(steps) == header["steps"] and summary["record"] == "summary",
                   "%s: %d step records for %d steps" % (where, len(steps), header["steps"]))
            distances = [least_distance(s["states"]) for s in steps] + [least_distance(summary["final_states"])]
            least = min(distances)
            expect(abs(least - cell) <= 0.0005 + 1e-9,
                   "%s: README %.3f m, the recorded states give %.6f m" % (where, cell, least))
            expect(abs(min(summary["min_distance_m"].values()) - least) <= 1e-9,
                   "%s: summary min distance %s, the states give %.9f m" % (where, summary["min_distance_m"], least))
            expect(summary["violation"] == (least < threshold - VIOLATION_TOLERANCE),
                   "%s: summary violation %s, least distance %.6f m against %.6f m"
                   % (where, summary["violation"], least, threshold))
            plans += len(steps)
            solved += sum(s["response"]["status"] == "solved" for s in steps)

    m = re.search(r"(\d+) of the (\d+) plans of these nine episodes were `solved`", block)
    expect(m is not None, "the block does not say how many plans were solved")
    if m:
        expect((int(m.group(1)), int(m.group(2))) == (solved, plans),
               "the README says %s of %s plans solved, the step records %d of %d"
               % (m.group(1), m.group(2), solved, plans))
    largest = sum(row[2] > max(row[0], row[1]) for row in table.values())
    m = re.search(r"DRCMPC keeps the largest margin in (\d+) of the 3 rows", block)
    expect(m is not None, "the block does not say in how many rows DRCMPC keeps the largest margin")
    if m:
        expect(int(m.group(1)) == largest, "the README says %s rows, its own table gives %d" % (m.group(1), largest))

    for f in failures:
        print("check_figures: " + f, file=sys.stderr)
    if failures:
        return 1
    print("check_figures: 9 episodes (%d plans, %d solved) agree with the README's block (threshold %.3f m)"
          % (plans, solved, threshold))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
