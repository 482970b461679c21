#!/usr/bin/env python3
"""The worked example of docs/python.md: the Scenario I snapshot planned by each planner, then
NMPC and DRCMPC driven against an adversarial obstacle, their paths and distances plotted.

    PYTHONPATH=build/python python3 examples/python/scenario1.py --out docs/images/python-scenario1.png

regenerates the figure committed in docs/images/. The model is the seeded fixture model (the
same one `drcmpc fixture-model` writes), so the run needs no model store and gives the same
episodes every time; pass --store DIR --model NAME to use a trained model instead.
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import drcmpc  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = REPO / "config" / "scenarios" / "scenario1.json"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="python-scenario1.png", help="the figure (PNG)")
    ap.add_argument("--store", help="a model store; default: the fixture model")
    ap.add_argument("--model", default="default", help="model name in --store")
    ap.add_argument("--steps", type=int, default=None, help="episode length (default: 80)")
    args = ap.parse_args()
    model = (drcmpc.ModelStore(args.store).load(args.model) if args.store
             else drcmpc.fixture_model())

    # 1. The snapshot: ego at (0, 0.5) at 10 m/s, an obstacle 10 m ahead at 1 m/s.
    print(f"Scenario I snapshot, model '{model.name}' (N_s = {model.samples[0]})")
    print(f"{'planner':8} {'status':8} {'iters':>5} {'a(0)':>7} {'delta(0)':>9} {'max risk':>9}")
    for kind in ("nmpc", "cmpc", "drcmpc"):
        planner = drcmpc.Planner(kind, model=model)
        r = planner.plan(ego=[0.0, 0.5, 0.0, 10.0], obstacles=[[10.0, 0.5, 0.0, 1.0]],
                         v_ref=15.0, epsilon=0.1)
        risk = f"{r.risk.max():.3g}" if r.risk.size else "-"
        print(f"{kind:8} {r.status:8} {r.iterations:5d} {r.controls[0, 0]:7.3f} "
              f"{r.controls[0, 1]:9.3f} {risk:>9}")

    # 2. Closed loop against the adversarial obstacle (it speeds up as the ego does).
    episodes = {}
    for kind in ("nmpc", "drcmpc"):
        episodes[kind] = drcmpc.simulate(SCENARIO, drcmpc.Planner(kind, model=model),
                                         behavior="adversarial", seed=1, epsilon=0.1,
                                         steps=args.steps)
    threshold = np.sqrt(episodes["nmpc"].d_safe)
    print(f"\nadversarial obstacle, {episodes['nmpc'].steps} steps; safe distance {threshold:.3f} m")
    print(f"{'planner':8} {'min distance [m]':>16} {'violation':>9} {'median solve [ms]':>17}")
    for kind, e in episodes.items():
        print(f"{kind:8} {e.distance.min():16.3f} {str(e.summary['violation']):>9} "
              f"{np.median(e.solve_ms):17.1f}")

    # 3. The figure: paths (top) and distance over time (bottom), over the first 3 s: the pass
    # (afterwards the ego drives away in the other lane).
    shown = min(30, episodes["nmpc"].steps)
    fig, (paths, dist) = plt.subplots(2, 1, figsize=(8, 6), constrained_layout=True)
    colors = {"nmpc": "tab:red", "drcmpc": "tab:blue"}
    for kind, e in episodes.items():
        x = e.states[: shown + 1]  # (K+1, agents, 4)
        paths.plot(x[:, 0, 0], x[:, 0, 1], color=colors[kind], label=f"ego, {kind.upper()}")
        paths.plot(x[:, 1, 0], x[:, 1, 1], color=colors[kind], linestyle="--",
                   label=f"obstacle (against {kind.upper()})")
        t = np.arange(shown + 1) * e.dt
        dist.plot(t, e.distance[: shown + 1, 0], color=colors[kind],
                  label=f"{kind.upper()} (min {e.distance.min():.3f} m)")
    paths.set_xlabel("px [m]")
    paths.set_ylabel("py [m]")
    paths.set_title(f"Scenario I, adversarial obstacle: paths over the first {shown * 0.1:.0f} s")
    paths.legend(fontsize=8, ncol=2, loc="lower right")
    dist.axhline(threshold, color="black", linewidth=0.8, linestyle=":",
                 label=f"sqrt(d_safe) = {threshold:.3f} m")
    dist.set_xlabel("t [s]")
    dist.set_ylabel("distance to obstacle [m]")
    dist.set_ylim(0.0, None)
    dist.set_title("distance over time")
    dist.legend(fontsize=8)
    fig.savefig(args.out, dpi=100, metadata={"Software": None})
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
