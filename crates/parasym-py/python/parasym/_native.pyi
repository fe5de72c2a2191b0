"""Type stubs of the native module ``parasym._native`` (Rust, PyO3)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Param = Union[Tuple[str, float, float], Dict[str, Any]]
_Skill = Union[str, Tuple[str, Sequence[_Param]], Dict[str, Any]]

__version__: str

class ParasymError(Exception): ...

class DatasetError(ParasymError):
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    field: Optional[str]
    row: Optional[int]
    errors: List["DatasetError"]

class ModelError(ParasymError): ...
class GoalError(ParasymError): ...
class PlanError(ParasymError): ...

class Manifest:
    def __init__(self, state_variables: Sequence[str], skills: Sequence[_Skill]) -> None: ...
    @staticmethod
    def from_json(text: str) -> Manifest: ...
    @staticmethod
    def read(path: _Path) -> Manifest: ...
    def to_json(self) -> str: ...
    def write(self, path: _Path) -> None: ...
    @property
    def state_variables(self) -> List[str]: ...
    @property
    def skill_names(self) -> List[str]: ...
    @property
    def skills(self) -> List[Tuple[str, List[Tuple[str, float, float]]]]: ...
    @property
    def theta_dim(self) -> int: ...

class Dataset:
    @staticmethod
    def from_arrays(
        episode: npt.ArrayLike,
        step: npt.ArrayLike,
        skill: Union[npt.ArrayLike, Sequence[str]],
        theta: Optional[npt.ArrayLike],
        s: npt.ArrayLike,
        s_next: npt.ArrayLike,
        reward: npt.ArrayLike,
        executed: npt.ArrayLike,
        manifest: Manifest,
    ) -> Dataset: ...
    @staticmethod
    def from_pandas(df: Any, manifest: Manifest) -> Dataset: ...
    def write_csv(self, path: _Path) -> None: ...
    def write_msgpack(self, path: _Path) -> None: ...
    @property
    def manifest(self) -> Manifest: ...
    def __len__(self) -> int: ...
    def episodes(self) -> npt.NDArray[np.int64]: ...
    def steps(self) -> npt.NDArray[np.int64]: ...
    def skill_ids(self) -> npt.NDArray[np.int64]: ...
    def skill_names(self) -> List[str]: ...
    def theta(self) -> npt.NDArray[np.float64]: ...
    def states(self) -> npt.NDArray[np.float64]: ...
    def next_states(self) -> npt.NDArray[np.float64]: ...
    def rewards(self) -> npt.NDArray[np.float64]: ...
    def executed(self) -> npt.NDArray[np.bool_]: ...
    def columns(self) -> Dict[str, Any]: ...

def read_csv(path: _Path, manifest: Manifest) -> Dataset: ...
def read_msgpack(path: _Path) -> Dataset: ...

class PlanStep:
    skill: str
    skill_index: int
    theta_lower: List[float]
    theta_upper: List[float]
    operator: str
    bound: float
    tries: int
    def theta_mid(self) -> List[float]: ...

class Plan:
    steps: List[PlanStep]
    predicted_success: float
    predicted_by: str
    open_loop_success: float
    closed_loop_success: float
    open_loop_from_images: Optional[float]
    open_loop_per_step: Optional[List[float]]
    theorem3_bound: float
    goal_operators: List[str]
    goals: List[str]
    problem_pddl: str
    plan_seconds: float
    def __len__(self) -> int: ...

class Model:
    def plan(
        self,
        goals: Sequence[str],
        start: Optional[npt.ArrayLike] = None,
        image: str = "nearest",
    ) -> Plan: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def load(path: _Path) -> Model: ...
    def domain_pddl(self) -> str: ...
    def describe(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def manifest(self) -> Manifest: ...
    @property
    def symbols(self) -> List[Dict[str, Any]]: ...
    @property
    def operators(self) -> List[Dict[str, Any]]: ...
    @property
    def start_symbols(self) -> List[str]: ...
    def state_symbols(self, state: npt.ArrayLike) -> List[str]: ...
    @property
    def stage_seconds(self) -> List[Tuple[str, float]]: ...
    @property
    def partitions(self) -> int: ...

def learn(
    dataset: Dataset,
    preset: Optional[Literal["auto", "catapult", "coffee"]] = None,
    eps: Optional[float] = None,
    min_samples: Optional[int] = None,
    min_partition_samples: Optional[int] = None,
    fast: bool = False,
    name: str = "learned",
    seed: int = 0,
    progress: Optional[Callable[[str, int, int], Any]] = None,
    cuts: Literal["both", "pairs", "outcomes", "none"] = "both",
    keep_outliers: bool = False,
    theta_eps: Optional[float] = None,
    partition_cut: Optional[str] = None,
) -> Model: ...

def solve(
    domain: _Path,
    problem: Optional[_Path] = None,
    heuristic: str = "zero",
    objective: str = "cost",
    algorithm: str = "lrtdp",
    epsilon: float = 1e-3,
    seed: int = 0,
    simulate: int = 0,
) -> Dict[str, Any]: ...

class NativeEnv:
    def __init__(self, domain: str, seed: int = 0) -> None: ...
    @property
    def manifest(self) -> Manifest: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def reset_to(self, state: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def step(self, skill: int, theta: Sequence[float]) -> Tuple[npt.NDArray[np.float64], float, bool]: ...
    def is_terminal(self, state: npt.ArrayLike) -> bool: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    def __copy__(self) -> "NativeEnv": ...
    def __deepcopy__(self, memo: Any) -> "NativeEnv": ...

class Exploration:
    stop: Literal["target_reached", "budget_spent", "interrupted"]
    rounds: List[Dict[str, Any]]
    dataset: Dataset

def explore(
    adapter: Any,
    manifest: Manifest,
    goal: List[str],
    budget: int,
    target: float,
    initial_transitions: int,
    round_transitions: int,
    growth: float,
    measure_runs: int,
    closed_loop: bool,
    random_share: float,
    max_steps: int,
    seed: int,
    dataset: Optional[str],
    preset: Optional[str],
    fast: bool,
    callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]],
) -> Exploration: ...
