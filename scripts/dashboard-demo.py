#!/usr/bin/env python3
"""Feeds a running drcmpc-service with a short demo for its dashboard (docs/dashboard.md): a
closed-loop Scenario I drive per planner (NMPC, CMPC, DRCMPC) over HTTP, each step starting where
the previous plan's first step ended, the obstacle moving at constant velocity. Each drive is a
client session of the service log (client_id demo-<planner>), so the dashboard's Live and
Playback views have real plans to show. Standard library only.

    python3 scripts/dashboard-demo.py [--url http://127.0.0.1:8080] [--steps 30] [--wait 120]

scripts/run.sh starts it in the background next to the service. Exit status 0, or 1 when the
service did not answer within --wait seconds or refused a plan.
"""
import argparse
import json
import math
import sys
import time
import urllib.error
import urllib.request


def call(url, path, body=None, timeout=30):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url + path, data=data, method="GET" if body is None else "POST",
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=timeout) as r:
        return json.load(r)


def drive(url, planner, steps):
    ego = {"px": 0.0, "py": 0.5, "theta": 0.0, "v": 10.0}
    obstacle = {"id": "obstacle-1", "px": 10.0, "py": 0.5, "theta": 0.0, "v": 1.0}
    u = {"a": 0.0, "delta": 0.0}
    for k in range(steps):
        r = call(url, "/v1/plan", {"client_id": f"demo-{planner}", "request_id": f"demo-{planner}-{k}",
                                   "planner": planner, "ego": ego, "obstacles": [obstacle],
                                   "u_prev": u, "v_ref": 15.0})
        px, py, theta, v = r["states"][1][:4]
        ego = {"px": px, "py": min(2.0, max(0.0, py)), "theta": theta % (2 * math.pi),
               "v": min(15.0, max(0.0, v))}
        u = {"a": r["controls"][0][0], "delta": r["controls"][0][1]}
        obstacle = dict(obstacle, px=obstacle["px"] + 0.1 * obstacle["v"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--wait", type=float, default=120.0, help="seconds to wait for the service")
    a = ap.parse_args()
    until = time.monotonic() + a.wait
    while True:
        try:
            call(a.url, "/v1/health", timeout=2)
            break
        except (urllib.error.URLError, OSError):
            if time.monotonic() > until:
                print(f"dashboard-demo: {a.url} did not answer within {a.wait:.0f} s", file=sys.stderr)
                return 1
            time.sleep(0.5)
    try:
        for planner in ("nmpc", "cmpc", "drcmpc"):
            drive(a.url, planner, a.steps)
    except urllib.error.HTTPError as e:
        print(f"dashboard-demo: {e.code} {e.read().decode(errors='replace')[:300]}", file=sys.stderr)
        return 1
    except (urllib.error.URLError, OSError) as e:
        print(f"dashboard-demo: {e}", file=sys.stderr)
        return 1
    print(f"dashboard-demo: {3 * a.steps} plans logged; the dashboard is at {a.url}/", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit(130)
