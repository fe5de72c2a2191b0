"""Closing the loop from Python: :func:`explore` learns, plans, runs the plan and collects where
the model is unsure, in any parameterized-action Gymnasium environment."""

from __future__ import annotations

import copy
import os
from typing import Any, Callable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._collect import _action, manifest_of
from ._native import Manifest
from ._native import explore as _explore

RoundCallback = Callable[[dict], Optional[bool]]


class _Adapter:
    """What the native loop steps: one environment, skills and θ turned into its actions as
    :func:`parasym.collect` turns them. ``copy()`` gives an adapter over a deep copy, so that
    every episode has an environment of its own."""

    def __init__(self, env: Any, manifest: Manifest) -> None:
        self.env = env
        self.manifest = manifest

    def copy(self) -> "_Adapter":
        return _Adapter(copy.deepcopy(self.env), self.manifest)

    def reset(self, seed: int) -> List[float]:
        obs, _ = self.env.reset(seed=int(seed))
        return np.asarray(obs, dtype=np.float64).reshape(-1).tolist()

    def step(self, k: int, theta: Sequence[float]) -> Tuple[List[float], float, bool, bool]:
        k, sent, _ = _action(self.env, self.manifest, int(k), theta)
        nxt, r, terminated, truncated, info = self.env.step((k, sent))
        executed = bool(info.get("executed", True)) if isinstance(info, dict) else True
        obs = np.asarray(nxt, dtype=np.float64).reshape(-1).tolist()
        return obs, float(r), executed, bool(terminated or truncated)


def explore(
    env: Any,
    goal: Sequence[str],
    budget: int = 20_000,
    *,
    target: float = 0.95,
    dataset: Optional[Union[str, "os.PathLike[str]"]] = None,
    seed: int = 0,
    preset: Optional[str] = None,
    fast: bool = False,
    initial_transitions: int = 250,
    round_transitions: int = 250,
    growth: float = 1.5,
    measure_runs: int = 100,
    closed_loop: bool = False,
    random_share: float = 0.25,
    max_steps: Optional[int] = None,
    callback: Optional[RoundCallback] = None,
) -> Any:
    """Collects data where the model is unsure until a plan for ``goal`` reaches ``target``
    measured success, or ``budget`` transitions are spent (docs/explore.md).

    Each round learns a model from all the data so far (``preset`` and ``fast`` as in
    :func:`parasym.learn`; the default preset is ``auto``), plans for ``goal`` (predicates over
    the state variables, as :meth:`Model.plan` reads them), runs the plan ``measure_runs`` times
    open loop (θ uniform in each step's range; with ``closed_loop``, the model's policy choosing
    again after every step) and counts how often the goal's predicates hold in the final
    observation. Below the target it collects the next round: a ``random_share``
    of random episodes, the rest probes from the states the plan's prefixes reach (θ inside and
    around the next step's range, or the skill least tried there) and from the model's rarest
    symbols. Round 0 collects ``initial_transitions`` at random, round 1
    ``round_transitions``, and each later round ``growth`` times more. Every executed
    transition counts against the budget and is kept, the measuring runs included.

    ``env`` follows :mod:`parasym.envs`' action convention (``Tuple(Discrete(k), Box(...))``,
    ``info["executed"]``; see :func:`parasym.collect`); ``reset(seed=...)`` must be
    deterministic. Every episode runs on its own ``copy.deepcopy(env)``, so the environment must
    support deep copies, and a seed gives the same run. An episode ends when the environment
    says ``terminated`` or ``truncated``, or after ``max_steps`` steps (default: the
    environment's ``max_steps`` attribute, else 20).

    With ``dataset`` (a ``.msgpack`` path), the whole dataset is written after every round,
    atomically, with a round-state file beside it; a call that finds the file resumes from it,
    and an interrupted run resumed ends with the same data as one never interrupted.

    ``callback(round)`` is called after each round with its report (a dict: ``round``,
    ``transitions``, ``symbols``, ``operators``, ``plan_steps``, ``predicted_success``,
    ``measured_success``, ``learn_seconds``, ``plan_seconds``, …); returning ``False`` stops the
    run (``stop == "interrupted"``), and an exception it raises stops the run and is raised.

    Returns an :class:`Exploration` (``stop``, ``rounds``, ``dataset``). Raises
    ``ValueError`` for a bad setting, :class:`GoalError` for a goal naming no state variable,
    ``TypeError`` for an environment that cannot be deep-copied, :class:`DatasetError` for a
    dataset file that cannot be resumed, and the environment's own exception when it fails.
    """
    counts = dict(
        budget=budget,
        initial_transitions=initial_transitions,
        round_transitions=round_transitions,
        measure_runs=measure_runs,
        seed=seed,
    )
    for name, value in counts.items():
        if int(value) < 0:
            raise ValueError(f"explore setting `{name}` = {value}: must not be negative")
    m = manifest_of(env)
    try:
        copy.deepcopy(env)
    except Exception as e:  # noqa: BLE001 - any failure means the same to the user
        raise TypeError(
            "parasym.explore runs every episode on its own copy.deepcopy(env), and this "
            f"environment cannot be deep-copied: {e}"
        ) from e
    if max_steps is None:
        u = getattr(env, "unwrapped", env)
        max_steps = int(getattr(u, "max_steps", None) or 20)
    return _explore(
        _Adapter(env, m),
        m,
        [str(g) for g in goal],
        int(budget),
        float(target),
        int(initial_transitions),
        int(round_transitions),
        float(growth),
        int(measure_runs),
        bool(closed_loop),
        float(random_share),
        int(max_steps),
        int(seed),
        None if dataset is None else os.fspath(dataset),
        preset,
        bool(fast),
        callback,
    )
