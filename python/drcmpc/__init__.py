"""drcmpc: distributionally robust contextual MPC among moving obstacles, in-process.

The planners, the closed-loop simulator, the model store and training of the C++ library
(drcmpc::core, drcmpc::io), with numpy arrays; and a reader of study directories
(drcmpc.study). docs/python.md describes the API with a worked example.

    import drcmpc
    model = drcmpc.fixture_model()
    planner = drcmpc.Planner("drcmpc", model=model)
    r = planner.plan(ego=[0, 0.5, 0, 10], obstacles=[[10, 0.5, 0, 1]], epsilon=0.1)
    r.status, r.controls[0], r.risk.max()
"""
from ._drcmpc import (  # noqa: F401  (the public API)
    Episode,
    FieldError,
    Model,
    ModelStore,
    Planner,
    PlannerConfig,
    PlanResponse,
    __version__,
    fixture_model,
    simulate,
    train,
)
from . import study  # noqa: F401

__all__ = [
    "Episode",
    "FieldError",
    "Model",
    "ModelStore",
    "Planner",
    "PlannerConfig",
    "PlanResponse",
    "__version__",
    "fixture_model",
    "simulate",
    "study",
    "train",
]
