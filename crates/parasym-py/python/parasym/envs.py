"""parasym's domains as Gymnasium environments with parameterized actions.

Each environment follows Masson et al.'s parameterized-action convention: the action space is
``Tuple(Discrete(k), Box(low, high, (M,)))``: a skill index and one parameter vector as wide as
the widest skill's Θ_o, its bounds the union of the skills' bounds per dimension. A skill reads
the first m values (its own dimensions) and ignores the rest. ``info["executed"]`` tells whether
the skill could run (its initiation set held). ``reset(seed=...)`` is deterministic.

- :class:`CatapultEnv`: the paper's catapult (§IV-A): ``shootAtAngle(θ)``, θ ∈ [0, 1.57], the
  state each wall's (x, y, φ). 10 shots per episode.
- :class:`CoffeeEnv`: the simulated make-coffee task (§IV-B): five skills, two with an angle.
- :class:`TreasureEnv`: the Treasure Game of Konidaris, Kaelbling & Lozano-Pérez (JAIR 2018):
  nine options without a parameter (the Box is empty), a normalized 9-variable state.
- :class:`PuckGateEnv` and :class:`PushGraspEnv`: physics test domains on MuJoCo with sensor
  noise (:mod:`parasym.envs_mujoco`, docs/physics.md). They need the ``mujoco`` package
  (``pip install parasym[physics]``), which is imported only when one of them is asked for.

A domain written in Rust (``domains::<name>``) is added by one variant of the native
``NativeEnv`` (crates/parasym-py/src/env.rs) and one subclass here.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._native import Manifest, NativeEnv


def parameterized_action_space(manifest: Manifest) -> spaces.Tuple:
    """``Tuple(Discrete(k), Box(...))`` for a manifest, the Box the per-dimension union of the
    skills' bounds (zero-width when no skill has parameters)."""
    skills = manifest.skills
    width = manifest.theta_dim
    low = np.full(width, np.inf)
    high = np.full(width, -np.inf)
    for _, params in skills:
        for j, (_, lo, hi) in enumerate(params):
            low[j] = min(low[j], lo)
            high[j] = max(high[j], hi)
    return spaces.Tuple(
        (spaces.Discrete(len(skills)), spaces.Box(low, high, shape=(width,), dtype=np.float64))
    )


class ParasymEnv(gym.Env):
    """A domain of the ``domains`` crate as a Gymnasium environment (see the module's doc)."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, domain: str, max_steps: int = 20) -> None:
        self._sim = NativeEnv(domain)
        self.domain = domain
        #: The state variables and skills, for :func:`parasym.collect` and :func:`parasym.learn`.
        self.manifest: Manifest = self._sim.manifest
        #: An episode is truncated after this many steps.
        self.max_steps = max_steps
        n = len(self.manifest.state_variables)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)
        self.action_space = parameterized_action_space(self.manifest)
        self._steps = 0

    @property
    def state_variables(self) -> list:
        return self.manifest.state_variables

    @property
    def state(self) -> np.ndarray:
        """The current state."""
        return self._sim.state

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode from the domain's start distribution (``options={"state": s}``:
        from state ``s``, where the domain can). The same seed gives the same episode; without
        one, the random stream goes on."""
        super().reset(seed=seed)
        self._steps = 0
        if options and "state" in options:
            obs = self._sim.reset_to(np.asarray(options["state"], dtype=np.float64))
        else:
            obs = self._sim.reset(seed)
        return obs, {}

    def step(self, action: Tuple[int, Any]) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        k, theta = action
        theta = np.asarray(theta, dtype=np.float64).reshape(-1)
        obs, reward, executed = self._sim.step(int(k), theta.tolist())
        self._steps += 1
        terminated = bool(self._sim.is_terminal(obs))
        truncated = self._steps >= self.max_steps and not terminated
        return obs, float(reward), terminated, truncated, {"executed": bool(executed)}


class CatapultEnv(ParasymEnv):
    """The catapult of the paper's virtual experiment (§IV-A). Goals over its state, e.g. all
    walls down: ``["|wall1.phi| > 1.2", "|wall2.phi| > 1.2", "|wall3.phi| > 1.2"]``."""

    def __init__(self, max_steps: int = 10) -> None:
        super().__init__("catapult", max_steps)


class CoffeeEnv(ParasymEnv):
    """The simulated make-coffee task (§IV-B); an episode ends when the goal is observed."""

    def __init__(self, max_steps: int = 20) -> None:
        super().__init__("coffee", max_steps)


class TreasureEnv(ParasymEnv):
    """The Treasure Game (JAIR 2018); an episode ends with the coin collected and the player back
    on the top row. Goal: ``["goldcoin.y > 0.9", "playery < 0.037"]``."""

    def __init__(self, max_steps: int = 1000) -> None:
        super().__init__("treasure", max_steps)


#: The domains by name.
DOMAINS = {"catapult": CatapultEnv, "coffee": CoffeeEnv, "treasure": TreasureEnv}

#: The MuJoCo domains by name: their class names in :mod:`parasym.envs_mujoco`, loaded on use.
PHYSICS_DOMAINS = {"puck_gate": "PuckGateEnv", "push_grasp": "PushGraspEnv"}


def __getattr__(name: str) -> Any:
    # ``from parasym.envs import PuckGateEnv`` imports mujoco only then.
    if name in PHYSICS_DOMAINS.values():
        from . import envs_mujoco

        return getattr(envs_mujoco, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make(name: str, **kwargs: Any) -> gym.Env:
    """The environment of a domain by name: ``"catapult"``, ``"coffee"``, ``"treasure"``, or
    one of the MuJoCo domains ``"puck_gate"`` and ``"push_grasp"`` (which need ``mujoco``)."""
    if name in PHYSICS_DOMAINS:
        return __getattr__(PHYSICS_DOMAINS[name])(**kwargs)
    try:
        cls = DOMAINS[name]
    except KeyError:
        known = sorted(list(DOMAINS) + list(PHYSICS_DOMAINS))
        raise ValueError(f"unknown domain {name!r} (one of {known})") from None
    return cls(**kwargs)


for _name, _cls in DOMAINS.items():
    _id = f"parasym/{_cls.__name__[:-3]}-v0"
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=f"parasym.envs:{_cls.__name__}")
for _cls_name in PHYSICS_DOMAINS.values():
    _id = f"parasym/{_cls_name[:-3]}-v0"
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=f"parasym.envs_mujoco:{_cls_name}")
