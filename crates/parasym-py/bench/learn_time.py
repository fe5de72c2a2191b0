"""Times `parasym.learn` from Python against `parasym learn` (Rust) on one dataset.

    python bench/learn_time.py PARASYM_BINARY [shots] [repeats]

Collects the shots from CatapultEnv (seed 1), writes them as CSV with their manifest, then
alternates: `parasym learn data.csv --manifest m.json --preset catapult --seed 1 --json`
(its own `stage_seconds` total and its wall time) and `parasym.learn(read_csv(...))` (wall
time and `stage_seconds`). Prints the medians.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import parasym
from parasym.envs import CatapultEnv


def main() -> None:
    binary = sys.argv[1]
    shots = int(sys.argv[2]) if len(sys.argv) > 2 else 3000
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    tmp = tempfile.mkdtemp(prefix="parasym-bench-")
    data = parasym.collect(CatapultEnv(), shots, seed=1)
    csv, man = os.path.join(tmp, "data.csv"), os.path.join(tmp, "m.json")
    data.write_csv(csv)
    data.manifest.write(man)
    rust_wall, rust_stage, py_wall, py_stage = [], [], [], []
    for _ in range(repeats):
        t = time.perf_counter()
        out = subprocess.run(
            [binary, "learn", csv, "--manifest", man, "--out", os.path.join(tmp, "model"),
             "--preset", "catapult", "--seed", "1", "--json"],
            check=True, capture_output=True, text=True,
        )
        rust_wall.append(time.perf_counter() - t)
        rust_stage.append(sum(s for _, s in json.loads(out.stdout)["stage_seconds"]))
        t = time.perf_counter()
        d = parasym.read_csv(csv, parasym.Manifest.read(man))
        model = parasym.learn(d, preset="catapult", seed=1)
        model.save(os.path.join(tmp, "py-model.msgpack"))
        py_wall.append(time.perf_counter() - t)
        py_stage.append(sum(s for _, s in model.stage_seconds))
    med = statistics.median
    print(json.dumps({
        "shots": shots,
        "repeats": repeats,
        "rust_wall_s": rust_wall, "python_wall_s": py_wall,
        "rust_stage_s": rust_stage, "python_stage_s": py_stage,
        "median_rust_wall_s": med(rust_wall), "median_python_wall_s": med(py_wall),
        "median_rust_stage_s": med(rust_stage), "median_python_stage_s": med(py_stage),
        "python_over_rust_wall": med(py_wall) / med(rust_wall) - 1,
    }, indent=1))


if __name__ == "__main__":
    main()
