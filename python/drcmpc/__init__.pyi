# Type stubs of the drcmpc package (the extension drcmpc._drcmpc and drcmpc.study).
# Units: SI, angles in rad. N: the planner's horizon; n: obstacles; K: episode steps; A: agents.
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import study as study

__version__: str

PathLike = Union[str, os.PathLike]
ArrayLike = Union[Sequence[float], npt.NDArray[np.float64]]
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

class FieldError(ValueError):
    """Bad input: str(e) is 'field: why', e.field names the field ('ego.v', 'obstacles[1].px')."""
    field: str

class PlannerConfig:
    """A planner configuration (config/planner.json's schema); PlannerConfig() is the defaults."""
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: PathLike) -> PlannerConfig: ...
    @staticmethod
    def from_dict(config: Mapping[str, Any]) -> PlannerConfig: ...
    @property
    def horizon(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def wheelbase(self) -> float: ...
    @property
    def v_ref(self) -> float: ...
    @property
    def y_ref(self) -> float: ...
    @property
    def d_safe(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def max_obstacles(self) -> int: ...
    @property
    def dr_formulation(self) -> str: ...
    @property
    def dr_support(self) -> str: ...
    @property
    def max_cpu_time(self) -> float: ...

class Model:
    """A CKME model (docs/model-format.md), read-only."""
    @staticmethod
    def load(path: PathLike) -> Model: ...
    @staticmethod
    def from_dict(model: Mapping[str, Any]) -> Model: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def version(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def frame(self) -> str: ...
    @property
    def output(self) -> str: ...
    @property
    def context(self) -> str: ...
    @property
    def lambda_(self) -> float: ...
    @property
    def metadata(self) -> Dict[str, Any]: ...
    @property
    def samples(self) -> IntArray:
        """(N,) N_s per step."""
    @property
    def input_length_scales(self) -> FloatArray:
        """(N,) [m]"""
    @property
    def output_length_scales(self) -> FloatArray:
        """(N,) [m]"""
    @property
    def epsilon(self) -> FloatArray:
        """(N,) calibrated MMD radius per step, NaN where none."""
    @property
    def steps(self) -> List[Dict[str, Any]]:
        """Per step: i, Z (N_s, dim z_i), P (N_s, 2), input/output_length_scale, epsilon."""
    def contexts(self, i: int) -> FloatArray:
        """(N_s, dim z_i) contexts of step i (1-based)."""
    def outputs(self, i: int) -> FloatArray:
        """(N_s, 2) [m] outputs of step i (1-based)."""

def fixture_model(samples: int = 8, seed: int = 7, episodes: int = 40) -> Model:
    """The seeded model of `drcmpc fixture-model` (no solver; milliseconds)."""

class ModelStore:
    """The versioned model store; safe across threads and processes."""
    def __init__(self, root: PathLike) -> None: ...
    @property
    def root(self) -> str: ...
    def names(self) -> List[str]: ...
    def has(self, name: str) -> bool: ...
    def versions(self, name: str) -> List[Dict[str, Any]]:
        """Ascending: version, active, path, size_bytes, data_path, data_size_bytes."""
    def active_version(self, name: str) -> int: ...
    def load(self, name: str, version: Optional[int] = None) -> Model: ...
    def publish(self, name: str, model: Model, activate: bool = True) -> int: ...
    def activate(self, name: str, version: int) -> None: ...

class PlanResponse:
    """A plan (docs/api.md). states/controls are read-only views; the rest are copies."""
    @property
    def status(self) -> str:
        """'solved', 'solved_soft' or 'fallback'."""
    @property
    def ok(self) -> bool: ...
    @property
    def request_id(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def fallback_cause(self) -> Optional[str]:
        """Status 'fallback': why it braked ('not_converged', 'check_rejected', 'internal_error',
        'worker_lost' or 'deadline'); None otherwise."""
    @property
    def planner(self) -> str: ...
    @property
    def model_name(self) -> str: ...
    @property
    def model_version(self) -> int: ...
    @property
    def states(self) -> FloatArray:
        """(N+1, 4) [px m, py m, theta rad, v m/s]"""
    @property
    def controls(self) -> FloatArray:
        """(N, 2) [a m/s^2, delta rad]"""
    @property
    def predictions(self) -> FloatArray:
        """(n, N, 2) [m] predicted obstacle positions p_obs(1..N)"""
    @property
    def obstacle_ids(self) -> List[str]: ...
    @property
    def predictors(self) -> List[str]: ...
    @property
    def risk(self) -> FloatArray:
        """DRCMPC: (n, N) [m^2] certified DR-CVaR bounds (<= 0 holds); (0, 0) otherwise."""
    @property
    def epsilon(self) -> FloatArray:
        """DRCMPC: (N,) requested radii; (0,) otherwise."""
    @property
    def epsilon_effective(self) -> FloatArray:
        """DRCMPC: (n, N) radii used; (0, 0) otherwise."""
    @property
    def dr_support(self) -> str: ...
    @property
    def dr_support_margin(self) -> FloatArray:
        """DRCMPC reachable support: (n, N); (0, 0) otherwise."""
    @property
    def saturation_radius(self) -> FloatArray:
        """DRCMPC: (n, N) radius beyond which nothing changes (NaN: not finite); (0, 0) otherwise."""
    @property
    def distance_to_distributions(self) -> FloatArray:
        """DRCMPC: (n, N) MMD distance from the embedding to the distributions; (0, 0) otherwise."""
    @property
    def dr_centre(self) -> str:
        """DRCMPC: 'distribution' or 'embedding'; '' otherwise."""
    @property
    def dr_kernel_length(self) -> float:
        """DRCMPC: [m] the ball's kernel length scale; 0 otherwise."""
    @property
    def support(self) -> List[List[Dict[str, Any]]]:
        """report_support: per obstacle, per step {samples, weights, box (or None), cells}."""
    @property
    def iterations(self) -> int: ...
    @property
    def solve_ms(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def max_slack(self) -> float: ...
    @property
    def solver_status(self) -> str: ...
    @property
    def warm_started(self) -> bool: ...
    @property
    def attempts(self) -> List[Dict[str, Any]]: ...
    def to_dict(self) -> Dict[str, Any]:
        """The JSON API's response, as `drcmpc plan` prints it (non-finite numbers: None)."""
    @staticmethod
    def from_dict(response: Dict[str, Any]) -> "PlanResponse":
        """The reverse of to_dict() (a service's answer, for example); FieldError on a bad field."""

class Planner:
    """'nmpc', 'cmpc' or 'drcmpc'; thread-safe (calls serialise, GIL released while solving)."""
    def __init__(
        self,
        kind: str,
        config: Union[PlannerConfig, Mapping[str, Any], PathLike, None] = None,
        model: Union[Model, PathLike, None] = None,
    ) -> None: ...
    def plan(
        self,
        request: Optional[Mapping[str, Any]] = None,
        *,
        ego: Union[ArrayLike, Mapping[str, float]] = ...,
        obstacles: Union[ArrayLike, Sequence[Union[ArrayLike, Mapping[str, Any]]]] = ...,
        u_prev: Union[ArrayLike, Mapping[str, float]] = ...,
        goal: Union[ArrayLike, Mapping[str, float], None] = ...,
        v_ref: Optional[float] = ...,
        y_ref: Optional[float] = ...,
        epsilon: Union[float, str, None] = ...,
        alpha: Optional[float] = ...,
        d_safe: Optional[float] = ...,
        request_id: str = ...,
        obstacle_ids: Sequence[str] = ...,
        planner: str = ...,
    ) -> PlanResponse:
        """Plans one request (a JSON API dict, or keyword arguments); FieldError if it is bad."""
    def reset_warm_start(self) -> None: ...
    @property
    def kind(self) -> str: ...
    @property
    def config(self) -> PlannerConfig: ...
    @property
    def model(self) -> Optional[Model]: ...

class Episode:
    """One simulated episode (docs/episode-log.md)."""
    @property
    def scenario(self) -> str: ...
    @property
    def planner(self) -> str: ...
    @property
    def agent_ids(self) -> List[str]: ...
    @property
    def behaviors(self) -> List[str]: ...
    @property
    def seed(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def d_safe(self) -> float: ...
    @property
    def model_name(self) -> str: ...
    @property
    def model_version(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def t(self) -> FloatArray:
        """(K,) [s]"""
    @property
    def states(self) -> FloatArray:
        """(K+1, A, 4) true states, the ego first."""
    @property
    def controls(self) -> FloatArray:
        """(K, 2) the ego's applied controls."""
    @property
    def distance(self) -> FloatArray:
        """(K+1, A-1) [m] ego-obstacle distances."""
    @property
    def statuses(self) -> List[str]: ...
    @property
    def solve_ms(self) -> FloatArray:
        """(K,) [ms]"""
    @property
    def iterations(self) -> IntArray:
        """(K,)"""
    @property
    def summary(self) -> Dict[str, Any]: ...
    def response(self, k: int) -> PlanResponse: ...
    def request(self, k: int) -> Dict[str, Any]: ...
    def records(self) -> List[Dict[str, Any]]: ...
    def write_log(self, path: PathLike) -> None: ...
    def summary_text(self) -> str: ...

def simulate(
    scenario: Union[PathLike, Mapping[str, Any]],
    planner: Union[str, Planner] = "nmpc",
    behavior: Optional[str] = None,
    seed: int = 1,
    epsilon: Union[float, str, None] = None,
    steps: Optional[int] = None,
    *,
    config: Union[PlannerConfig, Mapping[str, Any], PathLike, None] = None,
    model: Union[Model, PathLike, None] = None,
    deadline: float = 0.0,
) -> Episode:
    """One closed-loop episode, as `drcmpc simulate` runs it."""

def train(
    config_path: PathLike,
    store: Union[ModelStore, PathLike],
    name: Optional[str] = None,
    progress: Optional[Callable[[float, str], Any]] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Trains and publishes a model, as `drcmpc train` does."""
