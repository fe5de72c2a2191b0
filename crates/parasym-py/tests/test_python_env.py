"""A parameterized-action environment written in pure Python learns and plans."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import parasym


class Door(gym.Env):
    """A door at x = 0 that `push(force)` opens when force ∈ [0.6, 0.8]; `walk()` goes through
    an open door (to x = 1) and cannot run while it is closed."""

    skill_names = ["push", "walk"]
    state_variables = ["door.open", "agent.x"]

    def __init__(self):
        self.action_space = spaces.Tuple((spaces.Discrete(2), spaces.Box(0.0, 1.0, (1,), np.float64)))
        self.observation_space = spaces.Box(-np.inf, np.inf, (2,), np.float64)
        self.manifest = parasym.Manifest(
            self.state_variables, [("push", [("force", 0.0, 1.0)]), ("walk", [])]
        )
        self.max_steps = 4

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = np.array([0.0, self.np_random.uniform(-0.05, 0.05)])
        return self.s.copy(), {}

    def step(self, action):
        k, theta = action
        executed = True
        noise = self.np_random.uniform(-0.02, 0.02)
        if k == 0:
            if self.s[0] < 0.5 and 0.6 <= theta[0] <= 0.8:
                self.s = np.array([1.0 + noise, self.s[1]])
        elif self.s[0] > 0.5 and self.s[1] < 0.5:
            self.s = np.array([self.s[0], 1.0 + noise])
        else:
            executed = False
        return self.s.copy(), -1.0, bool(self.s[1] > 0.5), False, {"executed": executed}


def test_a_pure_python_env_learns_and_plans():
    env = Door()
    data = parasym.collect(env, 1_500, seed=0)
    assert data.manifest.skill_names == ["push", "walk"]
    assert not data.executed().all()
    model = parasym.learn(data, preset="catapult", eps=0.3, min_samples=10, fast=True)
    plan = model.plan(["agent.x > 0.5"])
    assert [s.skill for s in plan.steps] == ["push", "walk"]
    lo, hi = plan.steps[0].theta_lower[0], plan.steps[0].theta_upper[0]
    assert 0.55 <= lo <= hi <= 0.85
    final, _ = parasym.run_plan(env, plan, seed=5)
    assert final[1] > 0.5


def test_the_default_preset_is_auto_as_in_parasym_learn():
    data = parasym.collect(Door(), 1_500, seed=0)
    model = parasym.learn(data, fast=True)
    assert model.describe() == parasym.learn(data, preset="auto", fast=True).describe()
    assert model.describe() != parasym.learn(data, preset="catapult", fast=True).describe()
    plan = model.plan(["agent.x > 0.5"])
    assert [s.skill for s in plan.steps] == ["push", "walk"]


def test_a_manifest_is_derived_from_the_spaces():
    class Bare(Door):
        def __init__(self):
            super().__init__()
            del self.manifest

    m = parasym.manifest_of(Bare())
    assert m.skill_names == ["push", "walk"]
    assert m.skills[1][1] == [("theta0", 0.0, 1.0)]
