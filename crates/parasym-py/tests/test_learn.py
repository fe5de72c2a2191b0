"""learn, plan, the model's files, solve, and the GIL."""

import sys
import threading

import numpy as np
import pytest

import parasym
from conftest import cannon_manifest
from parasym.envs import CatapultEnv, CoffeeEnv

ALL_DOWN = ["|wall1.phi| > 1.2", "|wall2.phi| > 1.2", "|wall3.phi| > 1.2"]


def test_catapult_env_data_plans_all_walls_down(catapult_model, tmp_path):
    data, model = catapult_model
    assert len(data) == 3_000
    plan = model.plan(ALL_DOWN)
    assert len(plan) >= 3  # one shot cannot knock down three walls
    assert all(s.skill == "shootAtAngle" for s in plan.steps)
    for s in plan.steps:
        assert 0.0 <= s.theta_lower[0] <= s.theta_upper[0] <= 1.57
    # The first figure is the printed plan's own chance, run as it is: from the images here.
    assert plan.predicted_by == "images"
    assert plan.predicted_success == plan.open_loop_from_images
    assert plan.predicted_success > 0.5
    # The plan's own chance (open loop) is at most the policy's, which can act again.
    assert 0.0 <= plan.open_loop_success <= plan.closed_loop_success + 1e-9
    # Equation 2 from the data's images, for the data's start states: close to what running
    # the plan as it is in the simulator gives (each θ uniform in its step's range).
    assert plan.open_loop_from_images is not None
    assert len(plan.open_loop_per_step) == len(plan.steps)
    assert plan.open_loop_per_step[-1] <= plan.open_loop_per_step[0] <= 1.0
    env = CatapultEnv()
    rng = np.random.default_rng(5)
    wins = 0
    for run in range(100):
        state, _ = env.reset(seed=1000 + run)
        for s in plan.steps:
            theta = rng.uniform(s.theta_lower, s.theta_upper)
            state, *_ = env.step((s.skill_index, theta))
        wins += all(abs(state[env.manifest.state_variables.index(v)]) > 1.2 for v in ("wall1.phi", "wall2.phi", "wall3.phi"))
    assert abs(plan.open_loop_from_images - wins / 100) <= 0.1
    # Theorem 3's bound is the steps' Lemma 1 bounds summed (at most 1).
    assert all(s.bound >= 0.0 for s in plan.steps)
    # Each step's probabilities were counted from the data's tries.
    assert all(s.tries > 0 for s in plan.steps)
    assert plan.theorem3_bound == pytest.approx(min(1.0, sum(s.bound for s in plan.steps)))
    assert "(:goal" in plan.problem_pddl
    # The model's objects, files and PPDDL.
    assert any(sym["kind"] == "distributional" for sym in model.symbols)
    assert {op["skill"] for op in model.operators} == {"shootAtAngle"}
    domain = model.domain_pddl()
    assert "(:action" in domain
    model.save(tmp_path / "model.msgpack")
    again = parasym.Model.load(tmp_path / "model.msgpack")
    assert again.plan(ALL_DOWN).steps[0].operator == plan.steps[0].operator
    # solve() on the PPDDL gives the same fields as `parasym solve --json`.
    out = parasym.solve(domain, plan.problem_pddl, objective="maxprob")
    assert out["goal_probability"] == pytest.approx(plan.closed_loop_success, abs=1e-3)
    assert len(out["plan"]) == len(plan)
    for key in ["atoms", "actions", "value_s0", "states_seen", "solve_seconds", "simulation"]:
        assert key in out


def test_goal_and_model_errors_are_typed(catapult_model, tmp_path):
    _, model = catapult_model
    with pytest.raises(parasym.GoalError):
        model.plan(["wall9.phi > 1.2"])
    with pytest.raises(parasym.GoalError):
        model.plan(["wall1.phi >"])
    bad = tmp_path / "bad.msgpack"
    bad.write_bytes(b"\x93not a model")
    with pytest.raises(parasym.ModelError):
        parasym.Model.load(bad)
    with pytest.raises(ValueError):
        parasym.learn(parasym.collect(CatapultEnv(), 10), preset="catapults")
    with pytest.raises(ValueError, match="unknown cuts `some`"):
        parasym.learn(parasym.collect(CatapultEnv(), 10), cuts="some")
    with pytest.raises(ValueError, match="theta_epsilon = 0 is not in"):
        parasym.learn(parasym.collect(CatapultEnv(), 10), theta_eps=0.0)


def test_the_bound_follows_theta_eps(catapult_model):
    """Lemma 1's ε sets each searched step's grid, so no step's Theorem 3 bound exceeds it."""
    data, _ = catapult_model
    goal = ["|wall1.phi| > 1.2", "|wall2.phi| > 1.2", "|wall3.phi| > 1.2"]
    for eps in (0.05, 0.002):
        model = parasym.learn(data, preset="catapult", seed=1, theta_eps=eps)
        plan = model.plan(goal)
        assert 0.0 <= plan.theorem3_bound <= len(plan) * eps + 1e-12


def test_plan_from_a_given_start_state(catapult_model):
    data, model = catapult_model
    start = data.states()[0]
    plan = model.plan(["|wall1.phi| > 1.2"], start=start)
    assert len(plan) >= 1
    assert model.state_symbols(start)
    # A list does as well as an array.
    assert model.plan(["|wall1.phi| > 1.2"], start=start.tolist()).steps[0].operator == plan.steps[0].operator
    with pytest.raises(ValueError):
        model.plan(["|wall1.phi| > 1.2"], start=[1.0, 2.0])


def test_the_image_kind_changes_the_prediction_not_the_plan(catapult_model):
    _, model = catapult_model
    goal = ["|wall1.phi| > 1.2", "|wall2.phi| > 1.2", "|wall3.phi| > 1.2"]
    nearest = model.plan(goal)
    kernel = model.plan(goal, image="theta_kernel")
    assert [s.operator for s in kernel.steps] == [s.operator for s in nearest.steps]
    assert model.plan(goal, image="nearest").predicted_success == nearest.predicted_success
    assert 0.0 <= kernel.predicted_success <= 1.0
    with pytest.raises(ValueError, match="image: `kde` is not"):
        model.plan(goal, image="kde")


def test_theta_can_be_cut_by_regression(catapult_model):
    data, _ = catapult_model
    model = parasym.learn(data, preset="catapult", seed=1, fast=True, partition_cut="regression")
    assert len(model.plan(["|wall1.phi| > 1.2"])) >= 1
    with pytest.raises(ValueError, match="partition_cut: `trees` is not"):
        parasym.learn(data, preset="catapult", partition_cut="trees")


def test_reset_with_a_seed_is_deterministic():
    a, b = CatapultEnv(), CatapultEnv()
    np.testing.assert_array_equal(a.reset(seed=7)[0], b.reset(seed=7)[0])
    act = (0, np.array([0.8]))
    np.testing.assert_array_equal(a.step(act)[0], b.step(act)[0])
    assert not np.array_equal(a.reset(seed=7)[0], a.reset(seed=8)[0])
    assert isinstance(a.action_space.spaces[1].low, np.ndarray)
    c = CoffeeEnv()
    assert c.action_space.spaces[0].n == 5
    assert c.action_space.spaces[1].shape == (1,)
    d1 = parasym.collect(c, 50, seed=3)
    d2 = parasym.collect(CoffeeEnv(), 50, seed=3)
    np.testing.assert_array_equal(d1.next_states(), d2.next_states())
    assert not d1.executed().all()  # some skills could not run


def test_learn_releases_the_gil_and_reports_progress(catapult_model):
    data, _ = catapult_model
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1

    calls = []
    # With a long switch interval the counting thread gets the GIL from this one only when it
    # is released (or after half a second), so it counts while learn runs only if learn
    # released the GIL.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.5)
    t = threading.Thread(target=count)
    t.start()
    try:
        before = ticks
        model = parasym.learn(data, preset="catapult", fast=True, seed=2,
                              progress=lambda stage, d, n: calls.append((stage, d, n)))
        during = ticks - before
    finally:
        done.set()
        t.join()
        sys.setswitchinterval(interval)
    assert model.partitions >= 1
    # The counting thread ran while learn did: the GIL was released.
    assert during > 10_000
    assert calls and all(d <= n for _, d, n in calls)


def test_an_exception_in_progress_is_raised():
    data = parasym.collect(CatapultEnv(), 300, seed=4)

    def boom(stage, done, total):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        parasym.learn(data, fast=True, progress=boom)


def test_the_treasure_game_is_a_gymnasium_env_with_nine_options():
    from parasym.envs import TreasureEnv

    env = TreasureEnv()
    assert env.action_space.spaces[0].n == 9
    assert env.action_space.spaces[1].shape == (0,)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (9,)
    # At the start only `down_ladder` can run: every other option leaves the state as it was.
    ran = []
    for k in range(9):
        env.reset(seed=1)
        after, _, _, _, info = env.step((k, np.zeros(0)))
        ran.append(info["executed"])
        if not info["executed"]:
            np.testing.assert_array_equal(after, obs)
    assert sum(ran) == 1, ran
    d = parasym.collect(TreasureEnv(), 100, seed=2)
    assert d.states().shape[1] == 9


def _cannon_rows(n=400, seed=3):
    """One-shot episodes of the cannon: `fire(θ)` knocks the target down for θ in [0.4, 0.6]."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.0, 1.0, size=(n, 1))
    x = 5.0 + rng.uniform(-0.05, 0.05, size=n)
    hit = (theta[:, 0] >= 0.4) & (theta[:, 0] <= 0.6)
    s = np.column_stack([x, np.zeros(n)])
    s_next = np.column_stack([np.where(hit, x + 1.0, x), hit.astype(float)])
    return dict(
        episode=np.arange(n),
        step=np.zeros(n, dtype=int),
        skill=["fire"] * n,
        theta=theta,
        s=s,
        s_next=s_next,
        reward=-np.ones(n),
        executed=np.ones(n, dtype=bool),
    )


def test_learn_checks_the_data_as_the_cli_does():
    rows = _cannon_rows()
    miss = int(np.flatnonzero(rows["s_next"][:, 1] == 0.0)[7])
    rows["s_next"][miss, 0] = 1e6  # one bad reading
    data = parasym.Dataset.from_arrays(**rows, manifest=cannon_manifest())
    with pytest.warns(UserWarning, match=r"1000000 is an outlier .*the row is left out of learning"):
        model = parasym.learn(data, eps=0.3, min_samples=10, fast=True)
    # The outlier did not wipe out the skill: the model still plans the shot.
    plan = model.plan(["target.down > 0.5"])
    assert [s.skill for s in plan.steps] == ["fire"]
    with pytest.warns(UserWarning, match=r"kept \(keep_outliers=True\)"):
        parasym.learn(data, eps=0.3, min_samples=10, fast=True, keep_outliers=True)


def test_a_dataset_that_cannot_give_a_model_is_refused_in_one_line():
    rows = {k: v[:1] for k, v in _cannon_rows().items()}
    data = parasym.Dataset.from_arrays(**rows, manifest=cannon_manifest())
    with pytest.raises(parasym.DatasetError, match="the dataset cannot give a model"):
        parasym.learn(data)
