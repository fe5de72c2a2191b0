"""Collecting a :class:`~parasym.Dataset` from any parameterized-action Gymnasium environment,
and running a plan back in one."""

from __future__ import annotations

from typing import Any, Callable, List, Optional, Sequence, Tuple

import numpy as np

from ._native import Dataset, Manifest, Plan

Policy = Callable[[np.ndarray, np.random.Generator], Tuple[int, Sequence[float]]]


def manifest_of(env: Any) -> Manifest:
    """The manifest of an environment: its ``manifest`` attribute (a :class:`Manifest`) if it
    has one, else one derived from its spaces: state variables ``x0`` … (or the names in a
    ``state_variables`` attribute), and per action of the ``Discrete(k)`` part a skill
    ``skill{i}`` (or the names in ``skill_names``) with every dimension of the ``Box`` part.
    """
    u = getattr(env, "unwrapped", env)
    m = getattr(u, "manifest", None)
    if isinstance(m, Manifest):
        return m
    from gymnasium import spaces

    a = u.action_space
    if not (isinstance(a, spaces.Tuple) and len(a.spaces) == 2 and isinstance(a.spaces[0], spaces.Discrete)):
        raise TypeError(
            "a parameterized-action environment has action_space Tuple(Discrete(k), Box(...)); "
            f"got {a}"
        )
    k = int(a.spaces[0].n)
    box = a.spaces[1]
    low = np.asarray(box.low, dtype=np.float64).reshape(-1)
    high = np.asarray(box.high, dtype=np.float64).reshape(-1)
    n = int(np.prod(u.observation_space.shape))
    names = list(getattr(u, "state_variables", [f"x{i}" for i in range(n)]))
    skills = list(getattr(u, "skill_names", [f"skill{i}" for i in range(k)]))
    params = [(f"theta{j}", float(low[j]), float(high[j])) for j in range(low.size)]
    return Manifest(names, [(s, params) for s in skills])


def _bounds(m: Manifest) -> List[Tuple[np.ndarray, np.ndarray]]:
    out = []
    for _, params in m.skills:
        lo = np.array([p[1] for p in params], dtype=np.float64)
        hi = np.array([p[2] for p in params], dtype=np.float64)
        out.append((lo, hi))
    return out


def random_policy(m: Manifest) -> Policy:
    """The paper's collection policy: a skill uniformly at random, θ uniform in its bounds."""
    bounds = _bounds(m)

    def policy(obs: np.ndarray, rng: np.random.Generator) -> Tuple[int, np.ndarray]:
        k = int(rng.integers(len(bounds)))
        lo, hi = bounds[k]
        return k, rng.uniform(lo, hi)

    return policy


def _action(env: Any, m: Manifest, k: int, theta: Sequence[float]) -> Tuple[int, np.ndarray, np.ndarray]:
    """The full action (k, Box vector) and the skill's own θ as it reached the environment."""
    u = getattr(env, "unwrapped", env)
    box = u.action_space.spaces[1]
    width = int(np.prod(box.shape))
    own = len(m.skills[k][1])
    full = np.asarray(box.low, dtype=np.float64).reshape(-1).copy() if width else np.zeros(0)
    t = np.asarray(theta, dtype=np.float64).reshape(-1)[:own]
    full[: t.size] = t
    sent = full.astype(box.dtype).reshape(box.shape)
    lo, hi = _bounds(m)[k]
    recorded = np.clip(sent.reshape(-1)[:own].astype(np.float64), lo, hi)
    return k, sent, recorded


def collect(
    env: Any,
    n: int,
    policy: Optional[Policy] = None,
    seed: int = 0,
    max_steps: Optional[int] = None,
) -> Dataset:
    """Runs ``n`` skill executions in a parameterized-action Gymnasium environment (action
    space ``Tuple(Discrete(k), Box(...))``, Masson et al.'s convention) and returns them as a
    :class:`Dataset`.

    ``policy(obs, rng) -> (skill index, θ)`` chooses each action (default: a skill uniformly at
    random, θ uniform in its bounds). An episode ends when the environment says ``terminated``
    or ``truncated``, or after ``max_steps`` steps (default: the environment's ``max_steps``
    attribute, else 20). ``info["executed"]`` tells whether the skill could run (default
    True). The first reset uses ``seed``, so the same seed gives the same data.
    """
    if n < 1:
        raise ValueError("n must be at least 1")
    m = manifest_of(env)
    u = getattr(env, "unwrapped", env)
    if max_steps is None:
        max_steps = int(getattr(u, "max_steps", None) or 20)
    rng = np.random.default_rng(seed)
    pol = policy or random_policy(m)
    nvar = len(m.state_variables)
    width = m.theta_dim
    episode = np.zeros(n, dtype=np.int64)
    step = np.zeros(n, dtype=np.int64)
    skill = np.zeros(n, dtype=np.int64)
    theta = np.full((n, width), np.nan)
    s = np.zeros((n, nvar))
    s_next = np.zeros((n, nvar))
    reward = np.zeros(n)
    executed = np.zeros(n, dtype=bool)
    obs, _ = env.reset(seed=seed)
    ep, t = 0, 0
    for i in range(n):
        k, theta_i = pol(np.asarray(obs, dtype=np.float64), rng)
        k, sent, recorded = _action(env, m, int(k), theta_i)
        nxt, r, terminated, truncated, info = env.step((k, sent))
        episode[i], step[i], skill[i] = ep, t, k
        theta[i, : recorded.size] = recorded
        s[i] = np.asarray(obs, dtype=np.float64).reshape(-1)
        s_next[i] = np.asarray(nxt, dtype=np.float64).reshape(-1)
        reward[i] = float(r)
        executed[i] = bool(info.get("executed", True)) if isinstance(info, dict) else True
        t += 1
        obs = nxt
        if terminated or truncated or t >= max_steps:
            obs, _ = env.reset()
            ep, t = ep + 1, 0
    return Dataset.from_arrays(episode, step, skill, theta if width else None, s, s_next, reward, executed, m)


def run_plan(env: Any, plan: Plan, seed: int = 0, reset: bool = True) -> Tuple[np.ndarray, float]:
    """Runs a plan in an environment open loop, each step's θ drawn uniformly from its range
    (as the paper does); returns the final observation and the summed reward. With ``reset``
    the environment is reset with ``seed`` first."""
    rng = np.random.default_rng(seed)
    m = manifest_of(env)
    if reset:
        obs, _ = env.reset(seed=seed)
    else:
        obs = getattr(getattr(env, "unwrapped", env), "state", None)
    total = 0.0
    for st in plan.steps:
        lo, hi = np.asarray(st.theta_lower), np.asarray(st.theta_upper)
        theta = rng.uniform(lo, hi) if lo.size else np.zeros(0)
        k, sent, _ = _action(env, m, st.skill_index, theta)
        obs, r, terminated, truncated, _ = env.step((k, sent))
        total += float(r)
    return np.asarray(obs, dtype=np.float64), total
