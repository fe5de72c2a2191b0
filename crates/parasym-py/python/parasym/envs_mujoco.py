"""Physics test domains on MuJoCo, as parameterized-action Gymnasium environments.

Two small MuJoCo scenes, each with skills that take a real-valued θ, a dead end, a distractor
and sensor noise on every reading, made to test the learner on continuous, noisy physics (the
project's issue #23). They follow the convention of :mod:`parasym.envs`: the action is
``(skill index, θ vector as wide as the widest skill's Θ)``, a skill reads its own first
dimensions, ``info["executed"]`` says whether the skill could run, ``env.manifest`` is a
:class:`parasym.Manifest`, and ``reset(seed=...)`` is deterministic.

- :class:`PuckGateEnv`: strike a puck into a pocket behind a gate that a spring-loaded button
  latches open (a press too hard jams it shut for good).
- :class:`PushGraspEnv`: push a block into a gripper's reach, grasp it, open a drawer (a pull too
  hard breaks it) and place the block in the drawer.

Both read every state variable through Gaussian sensor noise (σ = 0.5 mm by default, ``noise=``),
so no reading repeats exactly; the skills and the preconditions act on the true simulator state.
``env.goal`` is the list of goal predicates for :meth:`parasym.Model.plan` and the CLI's
``--goal``; ``env.is_goal(state)`` tests a state, ``env.true_state`` is the noise-free state.
docs/physics.md describes the scenes, the windows where the skills work and what the learner
makes of them.

This module imports ``mujoco`` (``pip install parasym[physics]``, or ``pip install mujoco``); the
rest of the package works without it, and :mod:`parasym.envs` loads this module only when one of
these environments is asked for.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from ._native import Manifest
from .envs import parameterized_action_space

__all__ = ["MujocoSkillEnv", "PuckGateEnv", "PushGraspEnv"]


class MujocoSkillEnv(gym.Env):
    """What both scenes share: the parameterized action, the noisy observation, the episode.

    A subclass sets :attr:`STATE_VARIABLES`, :attr:`SKILLS` (``(name, [(parameter, lower,
    upper)])`` per skill, as in a :class:`~parasym.Manifest`), :attr:`GOAL` and
    :attr:`XML`, and implements :meth:`_start` (lay out a start state from ``self.np_random``),
    :meth:`_true_state`, :meth:`is_goal` and one method ``_skill_<index>(theta) -> bool`` per
    skill, which runs the skill on the simulator and says whether it could run.
    """

    metadata: Dict[str, Any] = {"render_modes": []}
    STATE_VARIABLES: List[str] = []
    SKILLS: List[Tuple[str, List[Tuple[str, float, float]]]] = []
    GOAL: List[str] = []
    XML: str = ""
    #: A plan made by hand from the scene's windows, as ``(skill, θ lower, θ upper)`` steps.
    HAND_PLAN: List[Tuple[str, List[float], List[float]]] = []

    def __init__(self, max_steps: int = 15, noise: float = 0.0005) -> None:
        if noise < 0:
            raise ValueError("noise must be non-negative")
        #: The state variables and skills, for :func:`parasym.collect` and :func:`parasym.learn`.
        self.manifest = Manifest(self.STATE_VARIABLES, self.SKILLS)
        #: The names of the skills, in the order of the action's index.
        self.skill_names = [name for name, _ in self.SKILLS]
        #: An episode is truncated after this many steps.
        self.max_steps = max_steps
        #: The standard deviation of the Gaussian noise on every reading (metres).
        self.noise = float(noise)
        #: The goal as predicates over the state variables (``Model.plan``, ``--goal``).
        self.goal = list(self.GOAL)
        self.model = mujoco.MjModel.from_xml_string(self.XML)
        self.data = mujoco.MjData(self.model)
        self.observation_space = spaces.Box(
            -np.inf, np.inf, shape=(len(self.STATE_VARIABLES),), dtype=np.float64
        )
        self.action_space = parameterized_action_space(self.manifest)
        self._bounds = [
            (np.array([p[1] for p in ps], dtype=np.float64), np.array([p[2] for p in ps], dtype=np.float64))
            for _, ps in self.SKILLS
        ]
        self._steps = 0
        self._obs = np.zeros(len(self.STATE_VARIABLES))
        # Before the first reset the scene is in a start state of an unseeded stream.
        self.reset()

    # --- for subclasses -------------------------------------------------------------------

    def _start(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _true_state(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def is_goal(self, state: Sequence[float]) -> bool:  # pragma: no cover - abstract
        """Whether a state (true or observed) satisfies :attr:`goal`."""
        raise NotImplementedError

    def _joint(self, name: str) -> Tuple[int, int]:
        """The qpos and qvel addresses of a joint."""
        j = self.model.joint(name)
        return int(j.qposadr[0]), int(j.dofadr[0])

    def _run(self, seconds: float) -> None:
        """Steps the simulator for ``seconds`` (in one call into MuJoCo)."""
        n = max(1, int(round(seconds / self.model.opt.timestep)))
        mujoco.mj_step(self.model, self.data, nstep=n)

    # --- the Gymnasium interface ----------------------------------------------------------

    @property
    def state_variables(self) -> List[str]:
        return list(self.STATE_VARIABLES)

    @property
    def true_state(self) -> np.ndarray:
        """The simulator's state without sensor noise, in the manifest's order."""
        return self._true_state()

    @property
    def state(self) -> np.ndarray:
        """The last observation (the state as the sensors read it)."""
        return self._obs.copy()

    def run_steps(
        self, steps: Sequence[Tuple[str, Sequence[float], Sequence[float]]], seed: int = 0
    ) -> bool:
        """Runs a plan given as ``(skill name, θ lower, θ upper)`` steps open loop from
        ``reset(seed=seed)``, each θ uniform in its step's range (a generator seeded with
        ``seed``), and says whether the true final state is a goal state. :attr:`HAND_PLAN` is
        one such plan; so is a plan of ``parasym plan --json`` read as
        ``(step["skill"], *step["theta_range"])``."""
        rng = np.random.default_rng(seed)
        self.reset(seed=seed)
        width = self.manifest.theta_dim
        for name, lo, hi in steps:
            k = self.skill_names.index(name)
            lo_a, hi_a = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
            theta = np.zeros(width)
            if lo_a.size:
                theta[: lo_a.size] = rng.uniform(lo_a, hi_a)
            self.step((k, theta))  # all steps, as parasym.run_plan runs a plan
        return bool(self.is_goal(self._true_state()))

    def _observe(self) -> np.ndarray:
        s = self._true_state()
        if self.noise > 0:
            s = s + self.np_random.normal(0.0, self.noise, size=s.shape)
        self._obs = s
        return s.copy()

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode from the scene's start distribution. The same seed gives the same
        episode (the same start, the same noise, the same physics); without one, the random
        stream goes on."""
        super().reset(seed=seed)
        self._steps = 0
        mujoco.mj_resetData(self.model, self.data)
        self._start()
        return self._observe(), {}

    def step(self, action: Tuple[int, Any]) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Runs skill ``action[0]`` with θ the first dimensions of ``action[1]`` (clipped to the
        skill's bounds). Reward −1 a step; ``terminated`` when the true state is a goal state."""
        k, theta = action
        k = int(k)
        if not 0 <= k < len(self.SKILLS):
            raise ValueError(f"skill index {k} out of range (0..{len(self.SKILLS) - 1})")
        lo, hi = self._bounds[k]
        t = np.asarray(theta, dtype=np.float64).reshape(-1)[: lo.size]
        if t.size < lo.size:
            raise ValueError(f"skill {self.skill_names[k]} takes {lo.size} parameter(s), got {t.size}")
        t = np.clip(t, lo, hi)
        executed = bool(getattr(self, f"_skill_{k}")(t))
        self._steps += 1
        obs = self._observe()
        terminated = bool(self.is_goal(self._true_state()))
        truncated = self._steps >= self.max_steps and not terminated
        return obs, -1.0, terminated, truncated, {"executed": executed}


# ---------------------------------------------------------------------------------------------
# Puck and gate

_GC = 0.12  # the gate's centre, x
_HW = 0.08  # half the width of the gate's opening and of the bay behind it
_R = 0.025  # the puck's radius
_WALL_Y = 0.66  # the top rail, in which the gate sits
_BAY_END = 0.90  # the felt floor of the bay ends here; the return channel follows

_PUCK_XML = f"""
<mujoco model="puck_gate">
  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>
  <default>
    <geom condim="3" solref="0.02 1" friction="0.25 0.005 0.0001"/>
  </default>
  <worldbody>
    <geom name="table" type="box" pos="0 0.25 -0.01" size="0.35 0.4 0.01"/>
    <geom name="felt" type="box" pos="{_GC} 0.775 -0.0105" size="{_HW} 0.125 0.01" friction="0.7 0.005 0.0001"/>
    <geom name="channel" type="box" pos="{_GC} 1.15 -0.011" size="{_HW} 0.25 0.01"/>
    <geom name="rail_left" type="box" pos="-0.36 0.25 0.03" size="0.01 0.42 0.03"/>
    <geom name="rail_right" type="box" pos="0.36 0.25 0.03" size="0.01 0.42 0.03"/>
    <geom name="rail_bottom" type="box" pos="0 -0.16 0.03" size="0.37 0.01 0.03"/>
    <geom name="top_left" type="box" pos="{(-0.37 + _GC - _HW) / 2} {_WALL_Y} 0.03" size="{(_GC - _HW + 0.37) / 2} 0.01 0.03"/>
    <geom name="top_right" type="box" pos="{(0.37 + _GC + _HW) / 2} {_WALL_Y} 0.03" size="{(0.37 - _GC - _HW) / 2} 0.01 0.03"/>
    <geom name="bay_left" type="box" pos="{_GC - _HW - 0.01} 1.035 0.03" size="0.01 0.365 0.03"/>
    <geom name="bay_right" type="box" pos="{_GC + _HW + 0.01} 1.035 0.03" size="0.01 0.365 0.03"/>
    <geom name="channel_end" type="box" pos="{_GC} 1.41 0.03" size="{_HW + 0.02} 0.01 0.03"/>
    <body name="puck" pos="0 0 {_R}">
      <joint name="puck_x" type="slide" axis="1 0 0"/>
      <joint name="puck_y" type="slide" axis="0 1 0"/>
      <joint name="puck_z" type="slide" axis="0 0 1"/>
      <geom name="puck" type="sphere" size="{_R}" mass="0.17" contype="3" conaffinity="3"/>
    </body>
    <body name="gate" pos="{_GC} {_WALL_Y} 0.03" gravcomp="1">
      <joint name="gate" type="slide" axis="0 0 1" range="0 0.1" limited="true" damping="20"/>
      <geom name="gate" type="box" size="{_HW} 0.01 0.03" mass="0.3" contype="2" conaffinity="2"/>
    </body>
    <body name="button" pos="0.6 0 0.05" gravcomp="1">
      <joint name="button" type="slide" axis="0 0 -1" range="0 0.025" limited="true" stiffness="1000" damping="15"/>
      <geom name="button" type="cylinder" size="0.02 0.01" mass="0.05" contype="0" conaffinity="0"/>
    </body>
    <body name="marker" pos="-0.6 0 0.01" gravcomp="1">
      <joint name="marker" type="slide" axis="0 1 0" range="-0.1 0.6" limited="true" damping="5"/>
      <geom name="marker" type="box" size="0.01 0.01 0.01" mass="0.05" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <equality>
    <joint name="catch" joint1="button" polycoef="0.014 0 0 0 0" active="false" solref="0.005 1" solimp="0.99 0.999 0.001"/>
  </equality>
  <actuator>
    <motor name="press" joint="button" ctrlrange="0 30" ctrllimited="true"/>
    <position name="gate" joint="gate" kp="400" ctrlrange="0 0.1" ctrllimited="true"/>
    <position name="marker" joint="marker" kp="50" ctrlrange="-0.1 0.6" ctrllimited="true"/>
  </actuator>
</mujoco>
"""


class PuckGateEnv(MujocoSkillEnv):
    """Strike a puck into the pocket behind a gate; a spring-loaded button latches the gate open.

    The scene (metres; the table's top at z = 0, y away from the player): a table 0.7 × 0.8 with
    rails, its far rail at y = 0.66 holding a gate 0.16 wide centred at x = 0.12. Behind the gate
    lies the pocket, a felt-floored bay (friction 0.7, the table's 0.25) from y = 0.66 to 0.90,
    and behind the bay a return channel. The puck (a sphere of radius 25 mm, 170 g, sliding
    without turning) starts on its spot at (0, 0) within ±2 mm.

    Skills (θ bounds in brackets):

    0. ``Strike(angle [-0.1, 0.5] rad, speed [1.5, 3.5] m/s)``: runs only with the puck on its
       start spot (within 5 mm): sets it sliding at ``speed``, heading ``angle`` from the +y
       axis toward +x, and simulates until it stops. With the gate open it comes to rest in the
       pocket for angle ≈ 0.10–0.26 rad and speed ≈ 2.0–2.5 m/s (faster: it crosses the felt
       into the channel, except near the window's angle edges, where the bay's walls slow it;
       slower or off line: it stops on the table or against the rail); with the gate shut it
       stops against the gate or the rail.
    1. ``PressButton(force [0, 20] N)``: presses the button (a slide of 1,000 N/m spring,
       critically damped) with ``force`` for 0.2 s. Travel of 6 mm or more latches the gate open
       (6.0–11.9 N); 12 mm or more (12.0 N and above) jams the button in its catch at 14 mm and
       drops the gate shut for good, open or not: a dead end. Always runs.
    2. ``ResetPuck()``: returns the puck to its start spot (within ±2 mm); runs only with the puck
       off the spot.
    3. ``SlideMarker(position [0, 0.5] m)``: moves a marker along a rail beside the table, a
       distractor. Always runs.

    State variables: ``puck.x``, ``puck.y`` (the puck's centre), ``button.depth`` (the button's
    travel: 0 at rest, 0.014 jammed), ``gate.height`` (0 shut, 0.1 open), ``marker.y``; each
    read with Gaussian noise of σ = ``noise`` (0.5 mm).

    Goal: the puck at rest in the pocket, ``["puck.y > 0.68", "puck.y < 0.9"]``; an episode ends
    there, or after ``max_steps`` (15) steps.
    """

    STATE_VARIABLES = ["puck.x", "puck.y", "button.depth", "gate.height", "marker.y"]
    SKILLS = [
        ("Strike", [("angle", -0.1, 0.5), ("speed", 1.5, 3.5)]),
        ("PressButton", [("force", 0.0, 20.0)]),
        ("ResetPuck", []),
        ("SlideMarker", [("position", 0.0, 0.5)]),
    ]
    GOAL = ["puck.y > 0.68", "puck.y < 0.9"]
    XML = _PUCK_XML
    HAND_PLAN = [("PressButton", [7.0], [11.0]), ("Strike", [0.14, 2.1], [0.22, 2.4])]

    #: The button's travel that latches the gate open, and the one that jams it (metres).
    LATCH_DEPTH = 0.006
    JAM_DEPTH = 0.012
    #: The puck's start spot and the radius within which it counts as on it.
    SPOT = (0.0, 0.0)
    SPOT_RADIUS = 0.005
    GATE_OPEN = 0.1

    def __init__(self, max_steps: int = 15, noise: float = 0.0005) -> None:
        self._addr: Dict[str, Tuple[int, int]] = {}
        super().__init__(max_steps, noise)

    def _a(self, name: str) -> Tuple[int, int]:
        if name not in self._addr:
            self._addr[name] = self._joint(name)
        return self._addr[name]

    def _place_puck(self) -> None:
        qx, vx = self._a("puck_x")
        jitter = self.np_random.uniform(-0.002, 0.002, size=2)
        d = self.data
        d.qpos[qx : qx + 3] = [self.SPOT[0] + jitter[0], self.SPOT[1] + jitter[1], 0.0]
        d.qvel[vx : vx + 3] = 0.0
        self._run(0.05)  # let the contact settle

    def _start(self) -> None:
        self._jammed = False
        self._latched = False
        self.data.eq_active[0] = 0
        qm, _ = self._a("marker")
        m0 = float(self.np_random.uniform(0.0, 0.5))
        self.data.qpos[qm] = m0
        self.data.ctrl[2] = m0
        self._place_puck()

    def _true_state(self) -> np.ndarray:
        d = self.data
        qx, _ = self._a("puck_x")
        return np.array(
            [
                d.qpos[qx],
                d.qpos[qx + 1],
                d.qpos[self._a("button")[0]],
                d.qpos[self._a("gate")[0]],
                d.qpos[self._a("marker")[0]],
            ]
        )

    def is_goal(self, state: Sequence[float]) -> bool:
        """The puck at rest in the pocket: 0.68 < puck.y < 0.9 (the bay's walls bound x)."""
        return 0.68 < float(state[1]) < _BAY_END

    def on_spot(self) -> bool:
        """Whether the puck (true position) is on its start spot: Strike's precondition."""
        x, y = self._true_state()[:2]
        return bool(np.hypot(x - self.SPOT[0], y - self.SPOT[1]) <= self.SPOT_RADIUS)

    def _skill_0(self, theta: np.ndarray) -> bool:
        """Strike(angle, speed)."""
        if not self.on_spot():
            return False
        angle, speed = float(theta[0]), float(theta[1])
        _, vx = self._a("puck_x")
        d = self.data
        d.qvel[vx] = speed * np.sin(angle)
        d.qvel[vx + 1] = speed * np.cos(angle)
        for _ in range(80):  # at most 4 s, checked every 50 ms
            self._run(0.05)
            if np.hypot(d.qvel[vx], d.qvel[vx + 1]) < 2e-3:
                break
        return True

    def _skill_1(self, theta: np.ndarray) -> bool:
        """PressButton(force)."""
        qb, _ = self._a("button")
        d = self.data
        deepest = float(d.qpos[qb])
        d.ctrl[0] = float(theta[0])
        n = int(round(0.2 / self.model.opt.timestep / 10))
        for _ in range(10):
            mujoco.mj_step(self.model, self.data, nstep=n)
            deepest = max(deepest, float(d.qpos[qb]))
        d.ctrl[0] = 0.0
        if not self._jammed:
            if deepest >= self.JAM_DEPTH:
                # The button passes its catch and stays down; the latch drops the gate for good.
                self._jammed = True
                self._latched = False
                d.eq_active[0] = 1
            elif deepest >= self.LATCH_DEPTH:
                self._latched = True
        d.ctrl[1] = self.GATE_OPEN if self._latched else 0.0
        self._run(0.3)  # the button springs back (or sits in its catch), the gate moves
        return True

    def _skill_2(self, theta: np.ndarray) -> bool:
        """ResetPuck()."""
        if self.on_spot():
            return False
        self._place_puck()
        return True

    def _skill_3(self, theta: np.ndarray) -> bool:
        """SlideMarker(position)."""
        self.data.ctrl[2] = float(theta[0])
        self._run(0.4)
        return True


# ---------------------------------------------------------------------------------------------
# Push to grasp

_H = 0.02  # half the block's side
_REACH = (0.22, 0.12)  # the centre of the gripper's reach on the table
_TRAY = (0.55, 0.30, 0.05)  # the drawer's tray, shut: the centre of its floor's top

_PUSH_XML = f"""
<mujoco model="push_grasp">
  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>
  <default>
    <geom condim="3" solref="0.02 1" friction="0.5 0.005 0.0001" contype="1" conaffinity="1"/>
  </default>
  <worldbody>
    <geom name="table" type="plane" size="1 1 0.01"/>
    <geom name="rail_left" type="box" pos="-0.26 0.05 0.03" size="0.01 0.26 0.03"/>
    <geom name="rail_right" type="box" pos="0.41 0.05 0.03" size="0.01 0.26 0.03"/>
    <geom name="rail_near" type="box" pos="0.075 -0.21 0.03" size="0.345 0.01 0.03"/>
    <geom name="rail_far" type="box" pos="0.075 0.31 0.03" size="0.345 0.01 0.03"/>
    <geom name="cabinet_top" type="box" pos="{_TRAY[0]} 0.335 0.125" size="0.09 0.115 0.005" contype="4" conaffinity="4"/>
    <body name="block" pos="0 0 {_H}">
      <joint name="block_x" type="slide" axis="1 0 0"/>
      <joint name="block_y" type="slide" axis="0 1 0"/>
      <joint name="block_z" type="slide" axis="0 0 1"/>
      <geom name="block" type="box" size="{_H} {_H} {_H}" mass="0.1" contype="7" conaffinity="7"/>
    </body>
    <body name="pusher" pos="0 0 {_H}">
      <joint name="pusher_x" type="slide" axis="1 0 0"/>
      <joint name="pusher_y" type="slide" axis="0 1 0"/>
      <geom name="pusher" type="sphere" size="0.012" mass="1" contype="2" conaffinity="2"/>
    </body>
    <body name="gripper" pos="0 0 0" gravcomp="1">
      <joint name="gripper_x" type="slide" axis="1 0 0" damping="40"/>
      <joint name="gripper_y" type="slide" axis="0 1 0" damping="40"/>
      <joint name="gripper_z" type="slide" axis="0 0 1" damping="40"/>
      <geom name="cup" type="cylinder" size="0.015 0.005" mass="0.5" contype="0" conaffinity="0"/>
    </body>
    <body name="tray" pos="{_TRAY[0]} {_TRAY[1]} {_TRAY[2]}" gravcomp="1">
      <joint name="drawer" type="slide" axis="0 -1 0" range="0 0.16" limited="true" frictionloss="6" damping="3"/>
      <geom name="tray_floor" type="box" pos="0 0 -0.005" size="0.075 0.085 0.005" mass="3" contype="4" conaffinity="4"/>
      <geom name="tray_front" type="box" pos="0 -0.08 0.02" size="0.075 0.005 0.02" mass="0.01" contype="4" conaffinity="4"/>
      <geom name="tray_back" type="box" pos="0 0.08 0.02" size="0.075 0.005 0.02" mass="0.01" contype="4" conaffinity="4"/>
      <geom name="tray_left" type="box" pos="-0.07 0 0.02" size="0.005 0.085 0.02" mass="0.01" contype="4" conaffinity="4"/>
      <geom name="tray_right" type="box" pos="0.07 0 0.02" size="0.005 0.085 0.02" mass="0.01" contype="4" conaffinity="4"/>
    </body>
    <body name="switch" pos="-0.4 0.3 0.02" gravcomp="1">
      <joint name="switch" type="slide" axis="1 0 0" range="0 0.01" limited="true" damping="4"/>
      <geom name="switch" type="box" size="0.01 0.01 0.01" mass="0.02" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <equality>
    <weld name="suction" body1="gripper" body2="block" active="false"/>
  </equality>
  <actuator>
    <velocity name="pusher_x" joint="pusher_x" kv="400" forcerange="-30 30" forcelimited="true"/>
    <velocity name="pusher_y" joint="pusher_y" kv="400" forcerange="-30 30" forcelimited="true"/>
    <position name="gripper_x" joint="gripper_x" kp="800"/>
    <position name="gripper_y" joint="gripper_y" kp="800"/>
    <position name="gripper_z" joint="gripper_z" kp="800"/>
    <motor name="pull" joint="drawer" ctrlrange="0 25" ctrllimited="true"/>
    <position name="switch" joint="switch" kp="200"/>
  </actuator>
</mujoco>
"""


class PushGraspEnv(MujocoSkillEnv):
    """Push a block into a gripper's reach, grasp it, open a drawer and place the block in it.

    The scene (metres; the table's top at z = 0): a table x ∈ [−0.25, 0.40], y ∈ [−0.20, 0.30]
    with rails; a 40 mm cube of 100 g (sliding without turning, friction 0.5) starting at
    (0, 0) within ±20 mm; a pusher finger (a sphere that touches only the block); an overhead
    gripper that holds by suction (a weld constraint switched on when the cup is on the block)
    and picks only within 70 mm of its pick point (0.22, 0.12); beside the table a cabinet whose
    drawer (a tray of 3 kg on a slide with 6 N of dry friction, its floor at z = 0.05) pulls out
    toward −y up to a stop at 0.16.

    Skills (θ bounds in brackets):

    0. ``Push(dx [0, 0.35], dy [−0.05, 0.25])``: runs only with the block on the table: the
       finger pushes it along x by dx, then along y by dy, at 0.4 m/s (each push from the side
       opposite its direction); the block slides on by about 10–25 mm after the finger stops.
       From the start, dx ≈ 0.16–0.24 with dy ≈ 0.06–0.14 leaves it in reach whatever its
       start (a wider, start-dependent region leaves it there from some starts).
    1. ``Grasp()``: runs only with the block on the table within reach (80 mm of the pick
       point) and nothing held: the gripper picks it up and holds it at its carry point (0.22,
       0.12), its centre 0.13 up.
    2. ``OpenDrawer(force [0, 25] N)``: pulls the drawer with ``force`` for 0.5 s. Below about
       6 N it does not move; 6.5–9 N opens it part way (0.02–0.14); about 9.5–17.5 N opens it
       to its stop; from about 18 N it hits the stop faster than 1 m/s, the stop breaks and the
       drawer runs out to the end of its rail (0.4): a dead end. Always runs.
    3. ``Place()``: runs only with the block held and the drawer open (0.12–0.17, not broken):
       the gripper lowers the block into the tray and lets go.
    4. ``ToggleLamp()``: flips a lamp switch beside the table (0 or 0.01), a distractor. Always
       runs.

    State variables: ``block.x``, ``block.y``, ``block.z`` (the block's centre: 0.02 on the
    table, about 0.13 held, 0.07 in the tray), ``drawer.pos`` (0 shut, 0.16 open, more broken),
    ``lamp.switch``; each read with Gaussian noise of σ = ``noise`` (0.5 mm).

    Goal: the block in the drawer, ``["block.x > 0.45"]`` (only the tray lies beyond the table's
    right rail); an episode ends there, or after ``max_steps`` (15) steps.
    """

    STATE_VARIABLES = ["block.x", "block.y", "block.z", "drawer.pos", "lamp.switch"]
    SKILLS = [
        ("Push", [("dx", 0.0, 0.35), ("dy", -0.05, 0.25)]),
        ("Grasp", []),
        ("OpenDrawer", [("force", 0.0, 25.0)]),
        ("Place", []),
        ("ToggleLamp", []),
    ]
    GOAL = ["block.x > 0.45"]
    XML = _PUSH_XML
    HAND_PLAN = [
        ("Push", [0.17, 0.07], [0.23, 0.13]),
        ("Grasp", [], []),
        ("OpenDrawer", [10.5], [16.5]),
        ("Place", [], []),
    ]

    REACH = _REACH
    REACH_RADIUS = 0.08
    #: The drawer's stop, the speed at which hitting it breaks it, and where a broken drawer ends.
    DRAWER_STOP = 0.16
    BREAK_SPEED = 1.0
    RAIL_END = 0.40
    #: The drawer's travel within which Place can put the block in the tray.
    OPEN_MIN, OPEN_MAX = 0.12, 0.17
    PUSH_SPEED = 0.4
    CARRY_Z = 0.155  # the gripper's height while carrying (the block's centre 25 mm below)
    _PUSHER_HOME = (-0.5, -0.5)

    def __init__(self, max_steps: int = 20, noise: float = 0.0005) -> None:
        self._addr: Dict[str, Tuple[int, int]] = {}
        super().__init__(max_steps, noise)
        self._drawer_joint = self.model.joint("drawer").id
        self._weld = self.model.equality("suction").id
        self._act = {self.model.actuator(i).name: i for i in range(self.model.nu)}

    def _a(self, name: str) -> Tuple[int, int]:
        if name not in self._addr:
            self._addr[name] = self._joint(name)
        return self._addr[name]

    def _start(self) -> None:
        m, d = self.model, self.data
        m.jnt_range[m.joint("drawer").id] = [0.0, self.DRAWER_STOP]
        d.eq_active[m.equality("suction").id] = 0
        self._held = False
        self._broken = False
        self._lamp = 0
        qb, _ = self._a("block_x")
        jitter = self.np_random.uniform(-0.02, 0.02, size=2)
        d.qpos[qb : qb + 3] = [jitter[0], jitter[1], 0.0]
        qp, _ = self._a("pusher_x")
        d.qpos[qp : qp + 2] = self._PUSHER_HOME
        qg, _ = self._a("gripper_x")
        home = [self.REACH[0], self.REACH[1], self.CARRY_Z]
        d.qpos[qg : qg + 3] = home
        d.ctrl[2:5] = home
        self._run(0.05)

    def _true_state(self) -> np.ndarray:
        d = self.data
        qb, _ = self._a("block_x")
        return np.array(
            [
                d.qpos[qb],
                d.qpos[qb + 1],
                d.qpos[qb + 2] + _H,
                d.qpos[self._a("drawer")[0]],
                d.qpos[self._a("switch")[0]],
            ]
        )

    def is_goal(self, state: Sequence[float]) -> bool:
        """The block in the drawer: block.x > 0.45."""
        return float(state[0]) > 0.45

    def on_table(self) -> bool:
        """Whether the block rests on the table (not held, not in the drawer)."""
        x, _, z = self._true_state()[:3]
        return bool(not self._held and z < _H + 0.005 and x < 0.42)

    def in_reach(self) -> bool:
        """Whether the block (true position) lies within the gripper's reach: Grasp's
        precondition, with the block on the table and nothing held."""
        x, y = self._true_state()[:2]
        return bool(np.hypot(x - self.REACH[0], y - self.REACH[1]) <= self.REACH_RADIUS)

    def _push_along(self, axis: int, dist: float) -> None:
        if abs(dist) < 1e-4:
            return
        d = self.data
        qb, _ = self._a("block_x")
        qp, vp = self._a("pusher_x")
        sign = 1.0 if dist > 0 else -1.0
        start = d.qpos[qb : qb + 2].copy()
        start[axis] -= sign * (_H + 0.012 + 0.01)  # the finger 10 mm behind the block
        d.qpos[qp : qp + 2] = start
        d.qvel[vp : vp + 2] = 0.0
        d.ctrl[0:2] = 0.0
        d.ctrl[axis] = sign * self.PUSH_SPEED
        self._run((abs(dist) + 0.01) / self.PUSH_SPEED)
        d.ctrl[0:2] = 0.0
        self._run(0.1)  # the finger stops; the block slides on and stops
        d.qpos[qp : qp + 2] = self._PUSHER_HOME
        d.qvel[vp : vp + 2] = 0.0

    def _skill_0(self, theta: np.ndarray) -> bool:
        """Push(dx, dy)."""
        if not self.on_table():
            return False
        self._push_along(0, float(theta[0]))
        self._push_along(1, float(theta[1]))
        self._run(0.05)
        return True

    def _move_gripper(self, x: float, y: float, z: float, seconds: float) -> None:
        self.data.ctrl[2:5] = [x, y, z]
        self._run(seconds)

    def _skill_1(self, theta: np.ndarray) -> bool:
        """Grasp()."""
        if not (self.on_table() and self.in_reach()):
            return False
        m, d = self.model, self.data
        x, y, z = self._true_state()[:3]
        cup = 0.005
        self._move_gripper(x, y, self.CARRY_Z, 0.3)
        self._move_gripper(x, y, z + _H + cup, 0.3)
        # Suction: weld the block to the cup where it is now.
        gid, bid = m.body("gripper").id, m.body("block").id
        rel = d.xpos[bid] - d.xpos[gid]
        m.eq_data[self._weld, 0:3] = 0.0
        m.eq_data[self._weld, 3:6] = rel
        m.eq_data[self._weld, 6:10] = [1.0, 0.0, 0.0, 0.0]
        d.eq_active[self._weld] = 1
        self._held = True
        self._move_gripper(x, y, self.CARRY_Z, 0.3)
        self._move_gripper(self.REACH[0], self.REACH[1], self.CARRY_Z, 0.3)
        return True

    def _skill_2(self, theta: np.ndarray) -> bool:
        """OpenDrawer(force)."""
        m, d = self.model, self.data
        qd, vd = self._a("drawer")
        pull = self._act["pull"]
        d.ctrl[pull] = float(theta[0])
        impact = 0.0
        dt = m.opt.timestep
        for i in range(int(round(0.9 / dt))):
            if i == int(round(0.5 / dt)):
                d.ctrl[pull] = 0.0
            mujoco.mj_step(m, d)
            if not self._broken and d.qpos[qd] >= self.DRAWER_STOP - 0.015 and d.qvel[vd] > 0:
                impact = max(impact, float(d.qvel[vd]))
                if impact > self.BREAK_SPEED:
                    # The stop breaks: the drawer runs on to the end of its rail.
                    self._broken = True
                    m.jnt_range[self._drawer_joint] = [0.0, self.RAIL_END]
        d.ctrl[pull] = 0.0
        return True

    def _skill_3(self, theta: np.ndarray) -> bool:
        """Place()."""
        p = float(self._true_state()[3])
        if not (self._held and not self._broken and self.OPEN_MIN <= p <= self.OPEN_MAX):
            return False
        d = self.data
        x, y = _TRAY[0], _TRAY[1] - p
        self._move_gripper(x, y, self.CARRY_Z, 0.4)
        self._move_gripper(x, y, _TRAY[2] + 2 * _H + 0.005 + 0.005, 0.3)
        d.eq_active[self._weld] = 0
        self._held = False
        self._run(0.2)
        self._move_gripper(x, y, self.CARRY_Z, 0.2)
        self._move_gripper(self.REACH[0], self.REACH[1], self.CARRY_Z, 0.3)
        return True

    def _skill_4(self, theta: np.ndarray) -> bool:
        """ToggleLamp()."""
        self._lamp = 1 - self._lamp
        self.data.ctrl[self._act["switch"]] = 0.01 * self._lamp
        self._run(0.2)
        return True
