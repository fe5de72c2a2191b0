"""The MuJoCo physics domains (parasym.envs_mujoco): the rules of each scene, determinism, the
hand-made plans, and the learner end to end on the puck-and-gate task."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import gymnasium as gym  # noqa: E402

import parasym  # noqa: E402
from parasym import envs  # noqa: E402
from parasym.envs import PuckGateEnv, PushGraspEnv  # noqa: E402

STRIKE, PRESS, RESET, MARKER = range(4)
PUSH, GRASP, OPEN, PLACE, LAMP = range(5)


def act(env, k, *theta):
    """One step of skill k with θ padded to the action's width."""
    t = np.zeros(env.manifest.theta_dim)
    t[: len(theta)] = theta
    return env.step((k, t))


@pytest.fixture
def puck():
    env = PuckGateEnv()
    env.reset(seed=1)
    return env


@pytest.fixture
def push():
    env = PushGraspEnv()
    env.reset(seed=1)
    return env


# --- puck and gate -----------------------------------------------------------------------------


def test_puck_manifest_and_action_space():
    env = PuckGateEnv()
    assert env.manifest.state_variables == ["puck.x", "puck.y", "button.depth", "gate.height", "marker.y"]
    assert env.manifest.skill_names == ["Strike", "PressButton", "ResetPuck", "SlideMarker"]
    assert env.manifest.theta_dim == 2
    assert env.action_space.spaces[0].n == 4
    # Per dimension the union of the skills' bounds: (angle, force, position), then speed.
    assert list(env.action_space.spaces[1].low) == [-0.1, 1.5]
    assert list(env.action_space.spaces[1].high) == [20.0, 3.5]
    assert isinstance(envs.make("puck_gate"), PuckGateEnv)
    assert isinstance(gym.make("parasym/PuckGate-v0").unwrapped, PuckGateEnv)


def test_a_strike_inside_the_window_pockets_the_puck(puck):
    _, _, _, _, info = act(puck, PRESS, 9.0)
    assert info["executed"] and puck.true_state[3] > 0.09  # the gate latched open
    obs, _, terminated, _, info = act(puck, STRIKE, 0.18, 2.25)
    assert info["executed"] and terminated
    assert puck.is_goal(puck.true_state) and 0.68 < obs[1] < 0.9


def test_a_strike_outside_the_window_misses(puck):
    act(puck, PRESS, 9.0)
    for angle, speed in [(0.18, 1.7), (0.18, 3.2), (-0.05, 2.25), (0.4, 2.25)]:
        act(puck, RESET)
        _, _, terminated, _, info = act(puck, STRIKE, angle, speed)
        assert info["executed"] and not terminated, (angle, speed)
        assert not puck.is_goal(puck.true_state)
    # Too fast: across the felt into the return channel.
    act(puck, RESET)
    act(puck, STRIKE, 0.18, 3.2)
    assert puck.true_state[1] > 0.9


def test_with_the_gate_shut_the_puck_stops_in_front_of_it(puck):
    _, _, terminated, _, _ = act(puck, STRIKE, 0.18, 2.25)
    assert not terminated and 0.55 < puck.true_state[1] < 0.66


def test_a_press_too_soft_leaves_the_gate_shut(puck):
    act(puck, PRESS, 4.0)
    s = puck.true_state
    assert s[3] < 0.01 and abs(s[2]) < 0.001  # gate shut, button back up


def test_a_press_too_hard_jams_the_gate_for_good(puck):
    act(puck, PRESS, 9.0)
    assert puck.true_state[3] > 0.09
    act(puck, PRESS, 15.0)  # jams, and the latch drops the gate
    s = puck.true_state
    assert abs(s[2] - 0.014) < 0.001 and s[3] < 0.01
    act(puck, PRESS, 9.0)  # a good press no longer opens it
    assert puck.true_state[3] < 0.01
    _, _, terminated, _, _ = act(puck, STRIKE, 0.18, 2.25)
    assert not terminated


def test_strike_runs_only_on_the_spot_and_reset_only_off_it(puck):
    assert not act(puck, RESET)[4]["executed"]
    assert act(puck, STRIKE, 0.0, 2.0)[4]["executed"]
    assert not act(puck, STRIKE, 0.0, 2.0)[4]["executed"]
    assert act(puck, RESET)[4]["executed"]
    assert np.hypot(*puck.true_state[:2]) < 0.005
    assert act(puck, STRIKE, 0.0, 2.0)[4]["executed"]


def test_the_marker_is_a_distractor(puck):
    before = puck.true_state
    act(puck, MARKER, 0.4)
    after = puck.true_state
    assert abs(after[4] - 0.4) < 0.005
    assert np.allclose(before[:4], after[:4], atol=1e-4)


# --- push to grasp ----------------------------------------------------------------------------


def test_push_manifest_and_action_space():
    env = PushGraspEnv()
    assert env.manifest.state_variables == ["block.x", "block.y", "block.z", "drawer.pos", "lamp.switch"]
    assert env.manifest.skill_names == ["Push", "Grasp", "OpenDrawer", "Place", "ToggleLamp"]
    assert env.manifest.theta_dim == 2
    assert isinstance(envs.make("push_grasp"), PushGraspEnv)
    assert isinstance(gym.make("parasym/PushGrasp-v0").unwrapped, PushGraspEnv)


def test_grasp_cannot_run_with_the_block_out_of_reach(push):
    assert not push.in_reach()
    obs, _, _, _, info = act(push, GRASP)
    assert not info["executed"] and obs[2] < 0.03
    act(push, PUSH, 0.05, 0.0)  # still short of the reach
    assert not push.in_reach() and not act(push, GRASP)[4]["executed"]


def test_a_push_moves_the_block_by_contact(push):
    x0, y0 = push.true_state[:2]
    act(push, PUSH, 0.1, 0.05)
    x1, y1, z1 = push.true_state[:3]
    # The finger's travel plus a slide after it stops: more than θ, by less than 3 cm.
    assert 0.1 < x1 - x0 < 0.13 and 0.05 < y1 - y0 < 0.08 and abs(z1 - 0.02) < 0.002


def test_push_then_grasp_lifts_the_block(push):
    act(push, PUSH, 0.2, 0.1)
    assert push.in_reach()
    assert act(push, GRASP)[4]["executed"]
    s = push.true_state
    assert s[2] > 0.1 and np.hypot(s[0] - 0.22, s[1] - 0.12) < 0.01
    assert not act(push, PUSH, 0.1, 0.1)[4]["executed"]  # a held block is not pushed
    assert not act(push, GRASP)[4]["executed"]


def test_place_needs_the_drawer_open_and_the_block_held(push):
    act(push, OPEN, 13.0)
    assert abs(push.true_state[3] - 0.16) < 0.005
    assert not act(push, PLACE)[4]["executed"]  # nothing held
    act(push, PUSH, 0.2, 0.1)
    act(push, GRASP)
    _, _, terminated, _, info = act(push, PLACE)
    assert info["executed"] and terminated and push.is_goal(push.true_state)
    assert 0.06 < push.true_state[2] < 0.08  # on the tray's floor


def test_a_pull_too_soft_leaves_the_drawer_shut(push):
    act(push, OPEN, 5.0)
    assert push.true_state[3] < 0.01
    act(push, PUSH, 0.2, 0.1)
    act(push, GRASP)
    assert not act(push, PLACE)[4]["executed"]


def test_a_pull_too_hard_breaks_the_drawer_for_good(push):
    act(push, OPEN, 22.0)
    assert push.true_state[3] > 0.3  # off its stop, at the end of the rail
    act(push, PUSH, 0.2, 0.1)
    act(push, GRASP)
    assert not act(push, PLACE)[4]["executed"]
    act(push, OPEN, 13.0)
    assert not act(push, PLACE)[4]["executed"]


def test_the_lamp_is_a_distractor(push):
    before = push.true_state
    act(push, LAMP)
    after = push.true_state
    assert after[4] > 0.008 and np.allclose(before[:4], after[:4], atol=1e-4)
    act(push, LAMP)
    assert push.true_state[4] < 0.002


# --- both ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", [PuckGateEnv, PushGraspEnv])
def test_the_same_seed_gives_the_same_episode(cls):
    def episode(seed):
        env = cls()
        rng = np.random.default_rng(7)
        out = [env.reset(seed=seed)[0]]
        lo, hi = env.action_space.spaces[1].low, env.action_space.spaces[1].high
        for _ in range(6):
            k = int(rng.integers(len(env.skill_names)))
            obs, _, term, trunc, info = env.step((k, rng.uniform(lo, hi)))
            out.append(np.append(obs, info["executed"]))
            if term:
                break
        return np.concatenate(out)

    a, b = episode(3), episode(3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, episode(4))


@pytest.mark.parametrize("cls", [PuckGateEnv, PushGraspEnv])
def test_every_reading_is_noisy(cls):
    env = cls()
    obs, _ = env.reset(seed=5)
    truth = env.true_state
    err = obs - truth
    assert np.all(err != 0) and np.all(np.abs(err) < 5 * env.noise)
    readings = np.array([act(env, len(env.skill_names) - 1, 0.2)[0] - env.true_state for _ in range(40)])
    assert 0.3 * env.noise < readings.std() < 2 * env.noise
    quiet = cls(noise=0.0)
    obs, _ = quiet.reset(seed=5)
    assert np.array_equal(obs, quiet.true_state)


@pytest.mark.parametrize("cls", [PuckGateEnv, PushGraspEnv])
def test_the_hand_plan_reaches_the_goal(cls):
    env = cls()
    wins = sum(env.run_steps(env.HAND_PLAN, seed=s) for s in range(50))
    assert wins / 50 >= 0.9


@pytest.mark.parametrize("cls", [PuckGateEnv, PushGraspEnv])
def test_collect_gives_a_dataset_of_the_manifest(cls):
    env = cls()
    data = parasym.collect(env, 200, seed=2)
    assert data.manifest.skill_names == env.skill_names
    assert data.states().shape == (200, len(env.state_variables))
    assert not data.executed().all()  # some skills could not run
    assert np.array_equal(data.states(), parasym.collect(cls(), 200, seed=2).states())


def test_the_learner_plans_the_puck_into_the_pocket():
    env = PuckGateEnv()
    data = parasym.collect(env, 10_000, seed=1)
    model = parasym.learn(data)
    plan = model.plan(env.goal)
    steps = [(s.skill, list(s.theta_lower), list(s.theta_upper)) for s in plan.steps]
    wins = sum(env.run_steps(steps, seed=100 + i) for i in range(40))
    assert wins / 40 >= 0.9


def test_the_physics_doc_runs():
    """docs/physics.md's Python blocks run in order, in one namespace."""
    import pathlib
    import re

    doc = pathlib.Path(__file__).resolve().parents[3] / "docs" / "physics.md"
    blocks = re.findall(r"```python\n(.*?)```", doc.read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"{doc.name}, python block {i + 1}", "exec"), namespace)
    assert namespace["wins"] == 20
