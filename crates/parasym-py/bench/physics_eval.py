"""Measures the learner on the MuJoCo physics domains: collect, learn, plan, run the plan back.

    python bench/physics_eval.py [--env puck_gate push_grasp] [--seeds 1 2 3]
                                 [--rows N] [--runs 300] [--path cli|python|both]
                                 [--cli PARASYM_BINARY] [--out DIR] [--recollect]
                                 [--noise SIGMA]

For each environment and seed:

1. **Collect** N transitions with the random agent (``parasym.collect``, seed = the seed; N
   defaults to 20,000 for puck_gate and 30,000 for push_grasp) and write them in the project's
   dataset layout (docs/dataset-format.md): ``OUT/ENV/seed-S/data.csv`` and ``manifest.json``,
   with ``collect.json`` (rows, seconds, transitions per second). A directory that already holds
   them is reused, so learner changes are measured on the same data (``--recollect`` redoes
   them). ``--noise SIGMA`` sets the sensor noise (default the environments' 0.5 mm; another
   value collects into ``OUT/ENV-noise{SIGMA}/seed-S``), e.g. 0 to tell the noise's share of a
   failure from the physics'.
2. **Learn** with default settings: through the CLI, ``parasym learn data.csv --manifest
   manifest.json --out OUT/ENV/seed-S/cli --json`` (its output in ``learn.json``), and/or through
   Python, ``parasym.learn(parasym.read_csv(...))`` (the model saved as ``python/model.msgpack``).
3. **Plan** for the environment's goal (``env.goal``): ``parasym plan cli/model.msgpack --goal G
   … --json`` (saved as ``plan.json``), or ``Model.plan(env.goal)``.
4. **Run** the plan back ``--runs`` times open loop (``env.run_steps``: θ uniform in each step's
   range, run i from ``reset(seed=10_000 + i)``), and print the measured success (with its 95 %
   Wilson interval) beside the plan's predictions: closed loop, open loop by the symbolic
   model, open loop from the data's images, and the Theorem 3 bound.

The hand-made plan of each environment (``env.HAND_PLAN``) is run the same way once per
environment, as the reference the learner's plan should approach. Everything lands in
``OUT/summary.json`` (one record per environment, seed and path) and in a table on stdout.
A failure to learn or plan (no plan reaches the goal, a goal no symbol satisfies) is recorded
with its message, not raised. ``OUT`` defaults to ``target/physics-eval`` under the workspace,
``PARASYM_BINARY`` to ``target/debug/parasym`` (``cargo build -p parasym-cli``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import parasym
from parasym import envs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
DEFAULT_ROWS = {"puck_gate": 20_000, "push_grasp": 30_000}
RUN_SEED0 = 10_000

Step = Tuple[str, List[float], List[float]]


def wilson(k: int, n: int, z: float = 1.96) -> Tuple[float, float]:
    """The 95 % Wilson score interval of k successes in n runs."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def measure(env: Any, steps: Sequence[Step], runs: int) -> Dict[str, Any]:
    """Runs ``steps`` ``runs`` times open loop; the share of runs that end in the goal."""
    t = time.perf_counter()
    wins = sum(env.run_steps(steps, seed=RUN_SEED0 + i) for i in range(runs))
    lo, hi = wilson(wins, runs)
    return {
        "runs": runs,
        "successes": wins,
        "measured": wins / runs,
        "ci95": [lo, hi],
        "seconds": time.perf_counter() - t,
    }


def make_env(env_name: str, noise: Optional[float]) -> Any:
    """The environment, with its default sensor noise unless ``noise`` is given."""
    return envs.make(env_name) if noise is None else envs.make(env_name, noise=noise)


def collect(
    env_name: str, seed: int, rows: int, where: str, again: bool, noise: Optional[float] = None
) -> Dict[str, Any]:
    """Collects (or reuses) the dataset of one environment and seed."""
    csv, man, info = (os.path.join(where, f) for f in ("data.csv", "manifest.json", "collect.json"))
    env = make_env(env_name, noise)
    if not again and all(os.path.exists(p) for p in (csv, man, info)):
        with open(info, encoding="utf-8") as f:
            old = json.load(f)
        if old.get("rows") == rows and old.get("noise", env.noise) == env.noise:
            old["reused"] = True
            return old
    os.makedirs(where, exist_ok=True)
    t = time.perf_counter()
    data = parasym.collect(env, rows, seed=seed)
    seconds = time.perf_counter() - t
    data.write_csv(csv)
    data.manifest.write(man)
    executed = data.executed()
    skills = list(data.columns()["skill"])
    goal_rows = int(sum(env.is_goal(s) for s in data.next_states()))
    per_skill = {
        name: {
            "tried": sum(1 for s in skills if s == name),
            "executed": int(sum(1 for s, e in zip(skills, executed) if s == name and e)),
        }
        for name in env.skill_names
    }
    out = {
        "env": env_name,
        "seed": seed,
        "rows": rows,
        "noise": env.noise,
        "seconds": seconds,
        "transitions_per_second": rows / seconds,
        "episodes": int(len(set(data.columns()["episode"]))),
        "goal_rows": goal_rows,
        "skills": per_skill,
        "reused": False,
    }
    with open(info, "w", encoding="utf-8") as f:
        json.dump(out, f, indent=1)
    return out


def theta_pair(rng: Any) -> Tuple[List[float], List[float]]:
    """A plan JSON's ``theta_range`` as two lists, whether it holds lists or numbers."""
    lo, hi = rng
    as_list = lambda v: [float(x) for x in v] if isinstance(v, (list, tuple)) else [float(v)]
    return as_list(lo), as_list(hi)


def via_cli(binary: str, where: str, goal: Sequence[str]) -> Dict[str, Any]:
    """``parasym learn`` then ``parasym plan --json``; the plan's steps and predictions."""
    out_dir = os.path.join(where, "cli")
    t = time.perf_counter()
    learn = subprocess.run(
        [binary, "learn", os.path.join(where, "data.csv"), "--manifest",
         os.path.join(where, "manifest.json"), "--out", out_dir, "--json"],
        capture_output=True, text=True,
    )
    rec: Dict[str, Any] = {"path": "cli", "learn_wall_seconds": time.perf_counter() - t}
    if learn.returncode != 0:
        rec["error"] = f"learn failed: {learn.stderr.strip()[-2000:]}"
        return rec
    with open(os.path.join(where, "learn.json"), "w", encoding="utf-8") as f:
        f.write(learn.stdout)
    info = json.loads(learn.stdout)
    rec.update(
        symbols=info["symbols"], operators=info["operators"], partitions=info["partitions"],
        warnings=len(info["warnings"]),
        learn_seconds=sum(s for _, s in info["stage_seconds"]),
    )
    cmd = [binary, "plan", os.path.join(out_dir, "model.msgpack")]
    for g in goal:
        cmd += ["--goal", g]
    plan = subprocess.run(cmd + ["--json"], capture_output=True, text=True)
    if plan.returncode != 0:
        rec["error"] = f"plan failed: {plan.stderr.strip()[-2000:]}"
        return rec
    with open(os.path.join(where, "plan.json"), "w", encoding="utf-8") as f:
        f.write(plan.stdout)
    p = json.loads(plan.stdout)
    rec["steps"] = [(s["skill"], *theta_pair(s["theta_range"])) for s in p["plan"]]
    rec["predicted"] = p["predicted_success"]
    rec["predicted_closed_loop"] = p["closed_loop_success"]
    rec["predicted_open_loop"] = p["predicted_open_loop_symbolic"]
    rec["predicted_from_images"] = p["predicted_open_loop_from_images"]
    rec["theorem3_bound"] = p["theorem3_bound"]
    return rec


def via_python(where: str, goal: Sequence[str]) -> Dict[str, Any]:
    """``parasym.learn`` with its defaults, then ``Model.plan``."""
    manifest = parasym.Manifest.read(os.path.join(where, "manifest.json"))
    data = parasym.read_csv(os.path.join(where, "data.csv"), manifest)
    t = time.perf_counter()
    rec: Dict[str, Any] = {"path": "python"}
    try:
        model = parasym.learn(data)
    except parasym.ParasymError as e:
        rec["error"] = f"learn failed: {e}"
        return rec
    rec["learn_wall_seconds"] = time.perf_counter() - t
    os.makedirs(os.path.join(where, "python"), exist_ok=True)
    model.save(os.path.join(where, "python", "model.msgpack"))
    rec.update(
        symbols=len(model.symbols), operators=len(model.operators),
        learn_seconds=sum(s for _, s in model.stage_seconds),
    )
    try:
        plan = model.plan(list(goal))
    except (parasym.GoalError, parasym.PlanError) as e:
        rec["error"] = f"plan failed: {e}"
        return rec
    rec["steps"] = [(s.skill, list(s.theta_lower), list(s.theta_upper)) for s in plan.steps]
    rec["predicted"] = plan.predicted_success
    rec["predicted_closed_loop"] = plan.closed_loop_success
    rec["predicted_open_loop"] = plan.open_loop_success
    rec["predicted_from_images"] = plan.open_loop_from_images
    rec["theorem3_bound"] = plan.theorem3_bound
    return rec


def fmt_steps(steps: Sequence[Step]) -> str:
    def one(s: Step) -> str:
        name, lo, hi = s
        if not lo:
            return f"{name}()"
        return f"{name}(" + ", ".join(f"{a:.3g}–{b:.3g}" for a, b in zip(lo, hi)) + ")"

    return ", ".join(one(s) for s in steps)


def fmt(x: Optional[float]) -> str:
    return "—" if x is None else f"{x:.3f}"


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", nargs="+", default=["puck_gate", "push_grasp"],
                    choices=sorted(envs.PHYSICS_DOMAINS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[1])
    ap.add_argument("--rows", type=int, default=None,
                    help="transitions to collect (default: 20,000 puck_gate, 30,000 push_grasp)")
    ap.add_argument("--runs", type=int, default=300, help="open-loop runs of each plan")
    ap.add_argument("--path", choices=["cli", "python", "both"], default="cli")
    ap.add_argument("--cli", default=os.path.join(ROOT, "target", "debug", "parasym"))
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "physics-eval"))
    ap.add_argument("--recollect", action="store_true", help="collect again even if data exist")
    ap.add_argument("--noise", type=float, default=None,
                    help="sensor noise σ in metres (default: the environments' 0.0005)")
    args = ap.parse_args(argv)
    if args.path in ("cli", "both") and not os.access(args.cli, os.X_OK):
        ap.error(f"no parasym binary at {args.cli} (cargo build -p parasym-cli, or --cli)")

    records: List[Dict[str, Any]] = []
    for env_name in args.env:
        env = make_env(env_name, args.noise)
        hand = measure(env, env.HAND_PLAN, args.runs)
        hand.update(env=env_name, path="hand", steps=env.HAND_PLAN, noise=env.noise)
        records.append(hand)
        print(f"{env_name}: hand plan {fmt_steps(env.HAND_PLAN)}: "
              f"{hand['measured']:.3f} over {args.runs} runs", flush=True)
        rows = args.rows or DEFAULT_ROWS[env_name]
        for seed in args.seeds:
            folder = env_name if args.noise is None else f"{env_name}-noise{args.noise:g}"
            where = os.path.join(args.out, folder, f"seed-{seed}")
            c = collect(env_name, seed, rows, where, args.recollect, args.noise)
            print(f"{env_name} seed {seed}: {rows} rows ({'reused' if c['reused'] else 'collected'}"
                  f" at {c['transitions_per_second']:.0f}/s, {c['goal_rows']} reach the goal) "
                  f"in {where}", flush=True)
            paths = ["cli", "python"] if args.path == "both" else [args.path]
            for path in paths:
                rec = via_cli(args.cli, where, env.goal) if path == "cli" else via_python(where, env.goal)
                rec.update(env=env_name, seed=seed, rows=rows, noise=env.noise, collect=c)
                if "steps" in rec:
                    rec.update(measure(env, rec["steps"], args.runs))
                records.append(rec)
                head = f"  {path}: "
                if "symbols" in rec:
                    head += f"{rec['symbols']} symbols, {rec['operators']} operators, learn {rec['learn_seconds']:.1f} s; "
                if "error" in rec:
                    print(head + rec["error"].splitlines()[0], flush=True)
                else:
                    print(head + f"plan {fmt_steps(rec['steps'])}\n"
                          f"    measured {rec['measured']:.3f} [{rec['ci95'][0]:.3f}, {rec['ci95'][1]:.3f}]"
                          f" over {rec['runs']} runs; predicted {fmt(rec['predicted'])} (the top line:"
                          f" from the images {fmt(rec['predicted_from_images'])}, by the symbols"
                          f" {fmt(rec['predicted_open_loop'])}); closed loop {fmt(rec['predicted_closed_loop'])};"
                          f" Theorem 3 bound {fmt(rec['theorem3_bound'])}",
                          flush=True)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(records, f, indent=1)

    print("\n| env | noise | seed | path | symbols | operators | plan | measured | predicted | images | symbols | closed |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in records:
        if r["path"] == "hand":
            print(f"| {r['env']} | {r['noise']:g} | — | hand | — | — | {fmt_steps(r['steps'])} | "
                  f"{r['measured']:.3f} | — | — | — | — |")
            continue
        plan = fmt_steps(r["steps"]) if "steps" in r else r.get("error", "").splitlines()[0]
        print(f"| {r['env']} | {r['noise']:g} | {r['seed']} | {r['path']} | {r.get('symbols', '—')} | "
              f"{r.get('operators', '—')} | {plan} | {fmt(r.get('measured'))} | "
              f"{fmt(r.get('predicted'))} | {fmt(r.get('predicted_from_images'))} | "
              f"{fmt(r.get('predicted_open_loop'))} | {fmt(r.get('predicted_closed_loop'))} |")
    print(f"\nwrote {os.path.join(args.out, 'summary.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
