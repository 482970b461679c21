"""Concurrent plans from Python threads: safe (the calls serialise on one process-wide lock) and
the GIL is released while a plan solves."""
import threading
import time

import numpy as np

import drcmpc
from conftest import snapshot_request


def _receding_horizon(planner, kind, steps=6):
    """Plans `steps` receding-horizon steps; returns the stacked states."""
    request = snapshot_request(kind, 2)
    out = []
    for _ in range(steps):
        r = planner.plan(request)
        assert r.status in ("solved", "solved_soft", "fallback")
        out.append(r.states.copy())
        x1 = r.states[1]
        request["ego"] = dict(zip(("px", "py", "theta", "v"), map(float, x1)))
        request["u_prev"] = {"a": float(r.controls[0, 0]), "delta": float(r.controls[0, 1])}
    return np.stack(out)


def _run_threads(target, count):
    errors = []

    def guarded(i):
        try:
            target(i)
        except BaseException as e:  # a failure in a thread must fail the test
            errors.append(e)

    threads = [threading.Thread(target=guarded, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
        assert not t.is_alive(), "a planning thread hung"
    assert not errors, errors


def test_four_threads_with_their_own_planners_plan_as_sequentially(model):
    kinds = ["nmpc", "cmpc", "drcmpc", "drcmpc"]
    expected = [_receding_horizon(drcmpc.Planner(k, model=model), k) for k in kinds]
    got = [None] * 4
    planners = [drcmpc.Planner(k, model=model) for k in kinds]

    def work(i):
        got[i] = _receding_horizon(planners[i], kinds[i])

    _run_threads(work, 4)
    for i in range(4):
        assert np.array_equal(got[i], expected[i]), kinds[i]


def test_four_threads_sharing_one_planner(model):
    # No wall-clock deadline: what is checked is that interleaved calls stay correct, not fast.
    planner = drcmpc.Planner("drcmpc", model=model, config={"solver": {"max_cpu_time": 60}})
    results = [[] for _ in range(4)]

    def work(i):
        for _ in range(4):
            r = planner.plan(snapshot_request("drcmpc", 1 + i % 3))
            results[i].append(r)

    _run_threads(work, 4)
    n = planner.config.horizon
    for i, rs in enumerate(results):
        assert len(rs) == 4
        for r in rs:
            assert r.status in ("solved", "solved_soft")
            assert r.states.shape == (n + 1, 4) and r.risk.shape == (1 + i % 3, n)
            assert np.isfinite(r.states).all()


def test_the_gil_is_released_while_solving(model):
    planner = drcmpc.Planner("drcmpc", model=model)
    request = snapshot_request("drcmpc", 4)
    planner.plan(request)  # the first call builds lazily what it needs
    ticks = [0]
    stop = threading.Event()
    ticking = threading.Event()

    def counter():
        while not stop.is_set():
            ticks[0] += 1
            ticking.set()
            time.sleep(0.0005)

    t = threading.Thread(target=counter)
    t.start()
    try:
        # The counter runs before the solve starts: waited on, not slept for.
        assert ticking.wait(60), "the counter thread never ran"
        planner.reset_warm_start()
        before = ticks[0]
        r = planner.plan(request)
        during = ticks[0] - before
    finally:
        stop.set()
        t.join()
    # Holding the GIL for the whole solve (a cold DRCMPC plan around four obstacles, tens of
    # milliseconds) would let the counter tick at most once or twice.
    assert during >= 3, (during, r.solve_ms)


def test_planners_made_and_dropped_while_others_solve(model):
    """Building a planner sets its solver up and dropping it ends its MUMPS instance: both under
    the same lock as the solves of the other threads."""
    def work(i):
        for k in range(6):
            kind = ("nmpc", "cmpc", "drcmpc")[(i + k) % 3]
            r = drcmpc.Planner(kind, model=model).plan(snapshot_request(kind, 1 + k % 3))
            assert r.status in ("solved", "solved_soft"), (kind, r.status)

    _run_threads(work, 4)
