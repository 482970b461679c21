#!/usr/bin/env python3
"""Replay single plan requests taken from a study's episode logs, to compare solver settings.

  bench/plan_requests_bench.py sample STUDY_DIR OUT_DIR [--planner drcmpc] [--scenario scenario2]
                                      [--count 40] [--seed 1]
      Writes OUT_DIR/failed-NN.json (steps that did not end `solved`) and OUT_DIR/solved-NN.json
      (steps that did), --count of each, drawn with --seed from the logs in STUDY_DIR/runs.
  bench/plan_requests_bench.py run OUT_DIR --config PLANNER.json [--drcmpc build/bin/drcmpc]
                                   [--store models --model default] [--jobs 2]
      Plans every request once (cold, as `drcmpc plan` does) and prints, per group, the
      statuses, the total Ipopt iterations and the total solve time. Give PLANNER.json a large
      solver.max_cpu_time (e.g. {"solver": {"max_cpu_time": 1000}}): with the default 0.5 s
      deadline, machine load rather than the settings decides which solves fail.

docs/benchmarks.md ("DRCMPC convergence") records what this measured. A replayed request starts
cold, so it reproduces a study step exactly except for DRCMPC's one warm retry after a failed
cold solve.
"""
import argparse
import collections
import concurrent.futures
import glob
import json
import os
import random
import subprocess
import sys


def sample(args):
    failed, solved = [], []
    for path in sorted(glob.glob(os.path.join(args.study, "runs", "*.jsonl"))):
        name = os.path.basename(path)
        if not name.startswith(args.scenario + "." + args.planner):
            continue
        with open(path) as f:
            for line in f:
                rec = json.loads(line)
                if rec.get("record") != "step":
                    continue
                (solved if rec["response"]["status"] == "solved" else failed).append(rec["request"])
    if not failed and not solved:
        sys.exit(f"no {args.planner} steps of {args.scenario} in {args.study}/runs")
    rng = random.Random(args.seed)
    os.makedirs(args.out, exist_ok=True)
    for group, reqs in (("failed", failed), ("solved", solved)):
        rng.shuffle(reqs)
        for i, req in enumerate(reqs[: args.count]):
            with open(os.path.join(args.out, f"{group}-{i:02d}.json"), "w") as f:
                json.dump(req, f)
        print(f"{group}: {min(len(reqs), args.count)} of {len(reqs)} steps")


def run(args):
    files = sorted(glob.glob(os.path.join(args.requests, "*.json")))
    if not files:
        sys.exit(f"no requests in {args.requests} (make them with `sample`)")

    def plan(path):
        cmd = [args.drcmpc, "plan", "--store", args.store, "--model", args.model,
               "--config", args.config, path]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            return path, "error", 0, 0.0
        r = json.loads(p.stdout)
        return path, r["status"], r["iterations"], r["solve_ms"]

    with concurrent.futures.ThreadPoolExecutor(args.jobs) as ex:
        results = list(ex.map(plan, files))
    print(f"{'group':8} {'requests':>8} {'solved':>7} {'soft':>5} {'fallback':>8} {'error':>5}"
          f" {'iterations':>10} {'solve s':>8}")
    for group in ("failed", "solved"):
        rs = [r for r in results if os.path.basename(r[0]).startswith(group)]
        c = collections.Counter(r[1] for r in rs)
        print(f"{group:8} {len(rs):8d} {c['solved']:7d} {c['solved_soft']:5d} {c['fallback']:8d}"
              f" {c['error']:5d} {sum(r[2] for r in rs):10d} {sum(r[3] for r in rs) / 1e3:8.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sample")
    s.add_argument("study")
    s.add_argument("out")
    s.add_argument("--planner", default="drcmpc")
    s.add_argument("--scenario", default="scenario2")
    s.add_argument("--count", type=int, default=40)
    s.add_argument("--seed", type=int, default=1)
    r = sub.add_parser("run")
    r.add_argument("requests")
    r.add_argument("--config", required=True)
    r.add_argument("--drcmpc", default="build/bin/drcmpc")
    r.add_argument("--store", default="models")
    r.add_argument("--model", default="default")
    r.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    sample(args) if args.command == "sample" else run(args)


if __name__ == "__main__":
    main()
