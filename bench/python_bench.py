#!/usr/bin/env python3
"""The Python module's cost over the C++ library (docs/python.md, "Overhead"), as a table.

  PYTHONPATH=build/python python3 bench/python_bench.py [--drcmpc build/bin/drcmpc]
                                                       [--plans 300] [--episodes 3]

1. Call overhead of Planner.plan() over the C++ plan() it wraps, warm NMPC (a receding-horizon
   sequence: each solve warm-starts from the previous plan), median over --plans calls: the
   wall time of the Python call minus the wall time of the C++ Planner::plan() call inside it
   (timed by the binding around that call, PlanResponse._plan_call_ms; solve_ms, plan()'s own
   clock, leaves out the response's copy on return).
   The overhead is converting the request (dict or numpy keywords -> JSON -> PlanRequest, the
   reader the CLI uses), the lock, releasing and retaking the GIL, and wrapping the response.
   Reading arrays is timed apart: states/controls are views, the per-obstacle arrays copies.
2. A Scenario I DRCMPC episode (80 steps, adversarial obstacle, the fixture model): wall time of
   drcmpc.simulate() in this process against `drcmpc simulate` (a new process each run, model
   file loaded, log written), median of --episodes runs each, alternated.
A benchmark, not a test: the numbers depend on the machine and its load (printed with them).
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import drcmpc

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def loadavg():
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def median_us(values):
    return 1e6 * statistics.median(values)


def warm_nmpc_overhead(plans, form):
    """Median per-call overhead [s] and the median C++ solve [s] over a warm sequence."""
    planner = drcmpc.Planner("nmpc")
    overheads, solves = [], []
    ego = np.array([0.0, 0.5, 0.0, 10.0])
    obstacle = np.array([[30.0, 0.5, 0.0, 1.0]])
    u = np.zeros(2)
    for k in range(plans + 1):
        if k % 50 == 0:  # start over before the ego has passed the obstacle
            ego[:] = (0.0, 0.5, 0.0, 10.0)
            obstacle[0, 0] = 30.0
            u[:] = 0.0
            planner.reset_warm_start()
        if form == "dict":
            request = {"ego": dict(zip(("px", "py", "theta", "v"), ego.tolist())),
                       "u_prev": {"a": float(u[0]), "delta": float(u[1])},
                       "obstacles": [{"id": "o", "px": float(obstacle[0, 0]), "py": 0.5,
                                      "theta": 0.0, "v": 1.0}]}
            t0 = time.perf_counter()
            r = planner.plan(request)
            wall = time.perf_counter() - t0
        else:
            t0 = time.perf_counter()
            r = planner.plan(ego=ego, u_prev=u, obstacles=obstacle)
            wall = time.perf_counter() - t0
        if k % 50 != 0:  # warm solves only
            assert r.warm_started, k
            overheads.append(wall - 1e-3 * r._plan_call_ms)
            solves.append(1e-3 * r._plan_call_ms)
        ego = r.states[1].copy()
        u = r.controls[0].copy()
        obstacle[0, 0] += 0.1
    return statistics.median(overheads), statistics.median(solves)


def array_access(model):
    """Median time [s] to read each array of a 2-obstacle DRCMPC response."""
    r = drcmpc.Planner("drcmpc", model=model).plan(
        ego=[0, 0.5, 0, 10], obstacles=[[10, 0.5, 0, 1], [18, 1.5, 0, 2]], epsilon=0.1)
    out = {}
    for name in ("states", "controls", "predictions", "risk", "epsilon_effective"):
        times = []
        for _ in range(2000):
            t0 = time.perf_counter()
            getattr(r, name)
            times.append(time.perf_counter() - t0)
        out[name] = statistics.median(times)
    times = []
    for _ in range(200):
        t0 = time.perf_counter()
        r.to_dict()
        times.append(time.perf_counter() - t0)
    out["to_dict()"] = statistics.median(times)
    return out


def simulate_vs_cli(drcmpc_bin, episodes):
    scenario = os.path.join(REPO, "config", "scenarios", "scenario1.json")
    model = drcmpc.fixture_model()
    py, cli = [], []
    with tempfile.TemporaryDirectory() as tmp:
        model_path = os.path.join(tmp, "model.json")
        model.save(model_path)
        for _ in range(episodes):
            t0 = time.perf_counter()
            subprocess.run([drcmpc_bin, "simulate", "--scenario", scenario, "--planner", "drcmpc",
                            "--behavior", "adversarial", "--epsilon", "0.1", "--model",
                            model_path, "--out", os.path.join(tmp, "e.jsonl")],
                           check=True, stdout=subprocess.DEVNULL)
            cli.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            e = drcmpc.simulate(scenario, "drcmpc", behavior="adversarial", epsilon=0.1,
                                model=model)
            py.append(time.perf_counter() - t0)
            assert e.steps == 80
    return statistics.median(py), statistics.median(cli), py, cli


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--drcmpc", default=os.path.join(REPO, "build", "bin", "drcmpc"))
    ap.add_argument("--plans", type=int, default=300)
    ap.add_argument("--rounds", type=int, default=5,
                    help="rounds of --plans calls per form (the machine's load varies)")
    ap.add_argument("--episodes", type=int, default=3)
    args = ap.parse_args()
    print(f"drcmpc {drcmpc.__version__}, {os.cpu_count()} cores; at start: {loadavg()}")
    print()
    print(f"| warm NMPC, 1 obstacle, {args.plans} plans a round | median C++ plan() call | "
          f"median Python overhead, per round | lowest round |")
    print("|---|---|---|---|")
    for form in ("dict", "keywords"):
        rounds = [warm_nmpc_overhead(args.plans, form) for _ in range(args.rounds)]
        label = "request dict" if form == "dict" else "numpy keywords"
        calls = statistics.median(s for _, s in rounds)
        per_round = ", ".join(f"{1e6 * o:.1f}" for o, _ in rounds)
        print(f"| {label} | {1e3 * calls:.3f} ms | {per_round} us | "
              f"{1e6 * min(o for o, _ in rounds):.1f} us |")
    print()
    print("| reading a 2-obstacle DRCMPC response | median |")
    print("|---|---|")
    for name, t in array_access(drcmpc.fixture_model()).items():
        print(f"| {name} | {1e6 * t:.2f} us |")
    print()
    py, cli, pys, clis = simulate_vs_cli(args.drcmpc, args.episodes)
    print("| Scenario I DRCMPC episode (80 steps) | median wall | runs |")
    print("|---|---|---|")
    print(f"| drcmpc.simulate() | {py:.2f} s | {', '.join(f'{t:.2f}' for t in pys)} |")
    print(f"| drcmpc simulate (CLI) | {cli:.2f} s | {', '.join(f'{t:.2f}' for t in clis)} |")
    print(f"| Python / CLI | {py / cli:.3f} | |")
    print()
    print(f"at end: {loadavg()}")


if __name__ == "__main__":
    main()
