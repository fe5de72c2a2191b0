"""Times KDE bandwidth selection in scikit-learn and in this crate in the same run, and prints
the ratio.

The job: 10,000 standard-normal 3-D points, the crate's default grid of 20 bandwidths
(ratio sqrt 2, from 2^-9.5 to 1), 3-fold cross-validation by held-out log-likelihood
(scikit-learn: GridSearchCV(KernelDensity(), cv=KFold(3), n_jobs=2)).

Usage (from the workspace root):
    python crates/density/benches/sklearn_bandwidth.py
The Rust side is the bench `crates/density/benches/bandwidth.rs`, built in the bench profile and
run once (`DENSITY_BENCH_ONCE=1 cargo bench -p density --bench bandwidth`), so both sides are one
timed run each, back to back, on the same machine.

Exits 0 with a message, without timing anything, when scikit-learn is not installed.
"""
import os
import re
import subprocess
import sys
import time

try:
    import numpy as np
    from sklearn.model_selection import GridSearchCV, KFold
    from sklearn.neighbors import KernelDensity
    import sklearn
except ImportError as e:  # pragma: no cover
    print(f"skipping: scikit-learn is not available ({e})")
    sys.exit(0)


def sklearn_seconds(n=10_000, d=3, jobs=2):
    rng = np.random.default_rng(42)
    x = rng.standard_normal((n, d))
    grid = {"bandwidth": [2.0 ** (-(19 - k) / 2) for k in range(20)]}
    gs = GridSearchCV(KernelDensity(kernel="gaussian"), grid, cv=KFold(3), n_jobs=jobs)
    t = time.perf_counter()
    gs.fit(x)
    return time.perf_counter() - t, float(gs.best_params_["bandwidth"])


def rust_seconds():
    env = dict(os.environ, DENSITY_BENCH_ONCE="1")
    out = subprocess.run(
        ["cargo", "bench", "-q", "-p", "density", "--bench", "bandwidth"],
        check=True, capture_output=True, text=True, env=env,
    ).stdout
    m = re.search(r"bandwidth_cv_10k_3d_20x3 (\S+) s (\S+)", out)
    if not m:
        raise SystemExit(f"could not read the bench output:\n{out}")
    return float(m.group(1)), float(m.group(2))


if __name__ == "__main__":
    rust, rust_best = rust_seconds()
    sk, best = sklearn_seconds()
    print(f"scikit-learn {sklearn.__version__}: {sk:.2f} s (best bandwidth {best:.4f})")
    print(f"density: {rust:.3f} s (best bandwidth {rust_best:.4f}; different random data)")
    print(f"ratio scikit-learn / density: {sk / rust:.1f}x")
