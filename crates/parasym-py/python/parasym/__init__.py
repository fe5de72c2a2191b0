"""parasym: learning symbolic planning models from parameterized-skill executions.

Ames, Thackston & Konidaris, "Learning Symbolic Representations for Planning with
Parameterized Skills" (IROS 2018), from Python: datasets as numpy arrays, pandas frames or
files; :func:`learn` a :class:`Model`; :meth:`Model.plan` for goals over named state
variables; PPDDL out; :func:`solve` for any PPDDL problem; the paper's domains as Gymnasium
environments (:mod:`parasym.envs`) and :func:`collect` for any parameterized-action
environment, and :func:`explore` to collect where the model is unsure until a plan reaches its
goal.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any, Optional, Union

from ._native import (
    DatasetError,
    Dataset,
    Exploration,
    GoalError,
    Manifest,
    Model,
    ModelError,
    NativeEnv,
    ParasymError,
    Plan,
    PlanError,
    PlanStep,
    __version__,
    learn,
    read_csv,
    read_msgpack,
)
from ._native import solve as _solve
from ._collect import collect, manifest_of, run_plan
from ._explore import explore

__all__ = [
    "Dataset",
    "DatasetError",
    "Exploration",
    "GoalError",
    "Manifest",
    "Model",
    "ModelError",
    "NativeEnv",
    "ParasymError",
    "Plan",
    "PlanError",
    "PlanStep",
    "__version__",
    "collect",
    "explore",
    "learn",
    "manifest_of",
    "read_csv",
    "read_msgpack",
    "run_plan",
    "solve",
]

PathOrText = Union[str, "os.PathLike[str]"]


def _is_text(x: Any) -> bool:
    return isinstance(x, str) and "(define" in x


def solve(
    domain: PathOrText,
    problem: Optional[PathOrText] = None,
    heuristic: str = "zero",
    objective: str = "cost",
    algorithm: str = "lrtdp",
    epsilon: float = 1e-3,
    seed: int = 0,
    simulate: int = 0,
) -> dict:
    """Grounds a PPDDL problem and plans for it, as ``parasym solve --json``.

    ``domain`` and ``problem`` are file paths or PPDDL text (a string holding ``(define``),
    e.g. ``solve(model.domain_pddl(), plan.problem_pddl)``. Returns a dict with ``domain``,
    ``problem``, ``atoms``, ``actions``, ``value_s0``, ``goal_probability``,
    ``expected_cost``, ``states_seen``, ``states_stored``, ``bytes_per_state``,
    ``iterations``, ``heuristic_expansions``, ``ground_seconds``, ``solve_seconds``,
    ``plan`` (action names) and ``simulation`` (None unless ``simulate`` > 0).
    Raises :class:`PlanError` for unreadable files or an unsolvable problem.
    """
    if not (_is_text(domain) or _is_text(problem)):
        return _solve(domain, problem, heuristic, objective, algorithm, epsilon, seed, simulate)
    with tempfile.TemporaryDirectory(prefix="parasym-solve-") as tmp:
        paths = []
        for name, x in (("domain.pddl", domain), ("problem.pddl", problem)):
            if _is_text(x):
                path = os.path.join(tmp, name)
                with open(path, "w", encoding="utf-8") as f:
                    f.write(x)  # type: ignore[arg-type]
                paths.append(path)
            else:
                paths.append(x)
        return _solve(paths[0], paths[1], heuristic, objective, algorithm, epsilon, seed, simulate)
