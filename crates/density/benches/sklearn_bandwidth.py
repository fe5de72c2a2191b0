"""Times KDE bandwidth selection in scikit-learn and in this crate in the same run, and prints
the ratio.

The job: 10,000 standard-normal 3-D points, 20 bandwidths log-spaced over [0.01, 1]
(the crate's default grid), 3-fold cross-validation by held-out log-likelihood
(scikit-learn: GridSearchCV(KernelDensity(), cv=3, n_jobs=2)).

Usage (from the workspace root):
    python crates/density/benches/sklearn_bandwidth.py
It builds and runs `cargo bench -p density --bench bandwidth -- --quick`-style timing through the
crate's `bandwidth_time` example-free path: the Rust side is timed by the criterion bench
`crates/density/benches/bandwidth.rs`, run by this script with `cargo bench`.

Exits 0 with a message, without timing anything, when scikit-learn is not installed.
"""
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
    grid = {"bandwidth": np.logspace(-2, 0, 20)}
    gs = GridSearchCV(KernelDensity(kernel="gaussian"), grid, cv=KFold(3), n_jobs=jobs)
    t = time.perf_counter()
    gs.fit(x)
    return time.perf_counter() - t, float(gs.best_params_["bandwidth"])


def rust_seconds():
    out = subprocess.run(
        ["cargo", "bench", "-q", "-p", "density", "--bench", "bandwidth", "--",
         "--warm-up-time", "1", "--measurement-time", "5", "--noplot"],
        check=True, capture_output=True, text=True,
    ).stdout
    m = re.search(r"time:\s+\[\S+ \S+ (\S+) (\S+)", out)
    if not m:
        raise SystemExit(f"could not read the criterion output:\n{out}")
    value, unit = float(m.group(1)), m.group(2)
    return value * {"s": 1.0, "ms": 1e-3, "µs": 1e-6, "us": 1e-6}[unit]


if __name__ == "__main__":
    rust = rust_seconds()
    sk, best = sklearn_seconds()
    print(f"scikit-learn {sklearn.__version__}: {sk:.2f} s (best bandwidth {best:.4f})")
    print(f"density (median of criterion samples): {rust:.3f} s")
    print(f"ratio scikit-learn / density: {sk / rust:.1f}x")
