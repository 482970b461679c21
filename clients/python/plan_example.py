#!/usr/bin/env python3
"""Plan Scenario I with drcmpc-service over HTTP, using only the standard library.

    python3 clients/python/plan_example.py [--url http://127.0.0.1:8080] [--planner drcmpc]

Prints the plan's status, first control and the predicted obstacle positions; exits 1 on an
HTTP error (the service's {"error": {"code", "message", "field"}} is printed).
"""
import argparse
import json
import sys
import urllib.error
import urllib.request


def post(url, body):
    req = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as resp:
        return json.load(resp)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--planner", default="drcmpc", choices=["nmpc", "cmpc", "drcmpc"])
    args = ap.parse_args()
    request = {
        "request_id": "python-example",
        "planner": args.planner,
        "ego": {"px": 0.0, "py": 0.5, "theta": 0.0, "v": 10.0},
        "obstacles": [{"id": "obstacle-1", "px": 10.0, "py": 0.5, "theta": 0.0, "v": 1.0}],
    }
    try:
        plan = post(args.url + "/v1/plan", request)
    except urllib.error.HTTPError as e:
        print(f"HTTP {e.code}: {e.read().decode()}", file=sys.stderr)
        return 1
    except urllib.error.URLError as e:
        print(f"no answer from {args.url}: {e.reason}", file=sys.stderr)
        return 1
    a, delta = plan["controls"][0]
    print(f"status {plan['status']} ({plan['message']}), {plan['iterations']} iterations, "
          f"{plan['solve_ms']:.1f} ms, model {plan['model']}")
    print(f"first control: a = {a:.3f} m/s^2, delta = {delta:.4f} rad")
    for obstacle in plan["obstacles"]:
        path = ", ".join(f"({x:.2f}, {y:.2f})" for x, y in obstacle["predicted"])
        print(f"{obstacle['id']} ({obstacle['predictor']}): {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
