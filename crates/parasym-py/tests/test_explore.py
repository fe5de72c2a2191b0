"""`parasym.explore` on a Gymnasium environment written in Python: the stopping rule, resuming
after an interruption, and its errors."""

import copy

import numpy as np
import pytest
from test_python_env import Door

import parasym

GOAL = ["agent.x > 0.5"]
# A small schedule, so a run takes a few rounds of a few hundred transitions.
SMALL = dict(initial_transitions=300, round_transitions=200, measure_runs=20, fast=True, preset="catapult")


def arrays(d):
    return [d.episodes(), d.steps(), d.skill_ids(), d.theta(), d.states(), d.next_states(), d.rewards(), d.executed()]


def same_data(a, b):
    return len(a) == len(b) and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(arrays(a), arrays(b)))


def test_it_stops_once_the_measured_success_reaches_the_target():
    seen = []
    run = parasym.explore(Door(), GOAL, 5_000, target=0.95, seed=1, callback=seen.append, **SMALL)
    assert run.stop == "target_reached"
    last = run.rounds[-1]
    assert last["measured_success"] >= 0.95
    # Every round before the last measured below the target (or had no plan).
    assert all(r["measured_success"] is None or r["measured_success"] < 0.95 for r in run.rounds[:-1])
    assert [r["round"] for r in seen] == list(range(len(run.rounds)))
    assert last["transitions"] == len(run.dataset)
    assert run.dataset.manifest.skill_names == ["push", "walk"]
    # The data are the environment's: every executed walk started from an open door.
    walk = (run.dataset.skill_ids() == 1) & run.dataset.executed()
    assert walk.any() and (run.dataset.states()[walk, 0] > 0.5).all()


def test_closed_loop_measuring_reaches_the_target_too():
    run = parasym.explore(Door(), GOAL, 5_000, seed=1, closed_loop=True, **SMALL)
    assert run.stop == "target_reached" and run.rounds[-1]["measured_success"] >= 0.95


class Sealed(Door):
    """The door never opens: no plan can reach the goal."""

    def step(self, action):
        k, theta = action
        return self.s.copy(), -1.0, False, False, {"executed": k == 0}


def test_it_stops_when_the_budget_is_spent():
    run = parasym.explore(Sealed(), GOAL, 900, seed=2, **SMALL)
    assert run.stop == "budget_spent"
    assert 900 <= len(run.dataset) <= 900 + SMALL["measure_runs"] * 4
    assert all(r["measured_success"] in (None, 0.0) for r in run.rounds)


def test_an_interrupted_run_resumes_to_the_same_data(tmp_path):
    whole = parasym.explore(Door(), GOAL, 5_000, seed=3, **SMALL)
    assert len(whole.rounds) >= 2, "the test needs a run of several rounds"

    path = tmp_path / "door.msgpack"
    first = parasym.explore(Door(), GOAL, 5_000, seed=3, dataset=path, callback=lambda r: False, **SMALL)
    assert first.stop == "interrupted" and len(first.rounds) == 1
    assert path.exists() and same_data(parasym.read_msgpack(path), first.dataset)

    resumed = parasym.explore(Door(), GOAL, 5_000, seed=3, dataset=path, **SMALL)
    assert resumed.stop == whole.stop
    assert [r["transitions"] for r in resumed.rounds] == [r["transitions"] for r in whole.rounds]
    assert same_data(resumed.dataset, whole.dataset)
    assert same_data(parasym.read_msgpack(path), whole.dataset)
    # A finished file returns its run without running a round.
    again = parasym.explore(Door(), GOAL, 5_000, seed=3, dataset=path, callback=pytest.fail, **SMALL)
    assert again.stop == whole.stop and same_data(again.dataset, whole.dataset)


def test_the_same_seed_gives_the_same_run_on_a_native_domain():
    from parasym.envs import CoffeeEnv

    env = CoffeeEnv()
    twin = copy.deepcopy(env)
    a, b = env.reset(seed=7)[0], twin.reset(seed=7)[0]
    assert np.array_equal(a, b)
    goal = ["button.pressed > 0.5"]
    runs = [
        parasym.explore(CoffeeEnv(), goal, 600, initial_transitions=300, round_transitions=300, measure_runs=5, fast=True, seed=4)
        for _ in range(2)
    ]
    assert len(runs[0].dataset) >= 600 or runs[0].stop == "target_reached"
    assert same_data(runs[0].dataset, runs[1].dataset)
    untimed = [[{k: v for k, v in r.items() if not k.endswith("seconds")} for r in run.rounds] for run in runs]
    assert untimed[0] == untimed[1]


class Undeepcopyable(Door):
    def __deepcopy__(self, memo):
        raise RuntimeError("holds a simulator handle")


class Breaks(Door):
    def step(self, action):
        raise RuntimeError("the simulator crashed")


def test_bad_input_is_named():
    with pytest.raises(TypeError, match="cannot be deep-copied: holds a simulator handle"):
        parasym.explore(Undeepcopyable(), GOAL, 1_000)
    with pytest.raises(parasym.GoalError, match="nowhere"):
        parasym.explore(Door(), ["nowhere > 1"], 1_000)
    with pytest.raises(ValueError, match="`budget` = -5"):
        parasym.explore(Door(), GOAL, -5)
    with pytest.raises(ValueError, match="`measure_runs` = 0"):
        parasym.explore(Door(), GOAL, 1_000, measure_runs=0)
    with pytest.raises(ValueError, match="target"):
        parasym.explore(Door(), GOAL, 1_000, target=1.5)
    with pytest.raises(RuntimeError, match="the simulator crashed"):
        parasym.explore(Breaks(), GOAL, 1_000, **SMALL)

    def angry(report):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        parasym.explore(Door(), GOAL, 5_000, callback=angry, **SMALL)
