"""Times scikit-learn's DBSCAN on a CSV of points, for benches/dbscan.rs.

Usage: python sklearn_dbscan.py POINTS.csv EPS MIN_SAMPLES REPEATS
Prints one JSON line: {"seconds": best fit time, "n_clusters": ..., "n_noise": ..., versions}.
Exits with status 3 when scikit-learn cannot be imported, so the caller can skip.
"""
import json
import sys
import time

try:
    import numpy as np
    import sklearn
    from sklearn.cluster import DBSCAN
except ImportError:
    sys.exit(3)


def main():
    path, eps, min_samples, repeats = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    X = np.loadtxt(path, delimiter=",")
    best = float("inf")
    labels = None
    for _ in range(repeats):
        start = time.perf_counter()
        labels = DBSCAN(eps=eps, min_samples=min_samples).fit(X).labels_
        best = min(best, time.perf_counter() - start)
    print(json.dumps({
        "seconds": best,
        "n_clusters": int(labels.max() + 1),
        "n_noise": int((labels == -1).sum()),
        "labels_head": labels[:50].tolist(),
        "scikit-learn": sklearn.__version__,
        "numpy": np.__version__,
    }))


if __name__ == "__main__":
    main()
