#!/usr/bin/env python3
"""Calling overhead of haze.segments (docs/python.md): the wall time of haze.segments on N random
segments (NumPy arrays in, L and B out) against the time of its C++ loop alone (the same
evaluate_segment calls on the same rows, measured inside the module by haze._segments_seconds).
Best and median of R interleaved runs of each. A benchmark, not a test.

    PYTHONPATH=build/python python3 tools/bench_python.py [N] [R]
"""
import sys
import time

import numpy as np

import haze

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
rng = np.random.default_rng(1)
eye = rng.uniform(-5, 5, (n, 3))
d = rng.normal(size=(n, 3))
t0 = rng.uniform(0, 2, n)
t1 = t0 + rng.uniform(0, 10, n)
t1[::4] = np.inf
light = {"position": [0, 3, 0], "axis": [0, -1, 0], "intensity": 10, "distribution": {"spot": 10}}
medium = {"sigma_s": 0.1, "sigma_a": 0.02, "phase": "rayleigh"}

for method in ("closed-form", "graded:1e-6"):
    python_s, cpp_s = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        L, B = haze.segments(eye, d, t0, t1, light=light, medium=medium, method=method)
        python_s.append(time.perf_counter() - start)
        cpp_s.append(haze._segments_seconds(eye, d, t0, t1, light=light, medium=medium, method=method))
    assert np.all(np.isfinite(L)) and np.all(np.isfinite(B))
    p, c = min(python_s), min(cpp_s)
    pm, cm = np.median(python_s), np.median(cpp_s)
    print(f"{method:12s} n={n}: best haze.segments {p * 1e3:8.2f} ms, C++ loop {c * 1e3:8.2f} ms, "
          f"overhead {100 * (p - c) / c:+.2f} %; median {pm * 1e3:8.2f} ms against {cm * 1e3:8.2f} ms, "
          f"{100 * (pm - cm) / cm:+.2f} %")
