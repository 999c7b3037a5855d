#!/usr/bin/env python3
"""Calibrates the graded quadrature's multiplier per tolerance (methods/src/quadrature.cpp).

The calibration segments are random and are NOT the mpmath test tables, which stay held out
for the tests: H = σt·h log-uniform in [1e-6, 300], total orders 0..128 (random Legendre
series, spots ς^n, Rayleigh, HG truncations), rays passing near and far from the light,
finite and infinite segments. Their reference is the closed form (mixed error ≤ 1e-12 on the
mpmath tables), with its bound B, from `haze airlight`.

For each tolerance and panel kind (near φ, middle ρ, far s) the smallest multiplier on a grid
is chosen beyond which that kind meets a quarter of the tolerance on every calibration segment
while the other kinds are integrated to ~1e-14 (`graded-m:A/B/C`); the three errors then add
to at most 3/4 of it. At 1e-12 the reference's own error (up to ~7e-13) is part of what is
measured, so that point is conservative.

    python3 tools/calibrate_graded.py [--haze build/haze] [--count 3000] [--seed 1]

Prints the table to paste into graded_multiplier() and writes nothing in the repository.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile


def unit(rng):
    while True:
        v = [rng.gauss(0, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in v))
        if n > 1e-3:
            return [x / n for x in v]


def random_query(rng):
    light = [rng.uniform(-5, 5) for _ in range(3)]
    kind = rng.random()
    d = unit(rng)
    # Distance from the light to the ray's line: near (1e-4..1e-1), typical, far.
    h = 10 ** rng.uniform(-4, 1.5) if kind < 0.8 else 10 ** rng.uniform(1.5, 3)
    perp = unit(rng)
    dot = sum(a * b for a, b in zip(perp, d))
    perp = [p - dot * x for p, x in zip(perp, d)]
    pn = math.sqrt(sum(p * p for p in perp))
    perp = [p / pn for p in perp]
    x_h = h * 10 ** rng.uniform(-2, 2) * rng.choice([-1, 1])  # foot of the perpendicular along the ray
    eye = [l + h * p - x_h * x for l, p, x in zip(light, perp, d)]
    t0 = 0.0 if rng.random() < 0.4 else abs(x_h) * rng.uniform(0, 2)
    if rng.random() < 0.35:
        t1 = "inf"
    else:
        t1 = t0 + h * 10 ** rng.uniform(-3, 2.5)
    H = 10 ** rng.uniform(-6, math.log10(300))
    sigma_t = H / h
    sigma_s = sigma_t * rng.uniform(0.05, 1)
    order_kind = rng.random()
    if order_kind < 0.15:
        phase, dist = "isotropic", "isotropic"
    elif order_kind < 0.3:
        phase, dist = "rayleigh", {"power": [0] * rng.choice([1, 2, 4, 8, 16, 32, 64]) + [1]}
    elif order_kind < 0.4:
        # Narrow lobes at high order: a spot ς^n (n up to 160) and a strongly forward HG.
        phase = {"legendre": [(2 * k + 1) * 0.9 ** k for k in range(rng.randint(8, 48) + 1)]}
        dist = {"power": [0] * rng.randint(32, 80) + [1]}
    elif order_kind < 0.55:
        g = rng.uniform(0.1, 0.9)
        n = rng.randint(2, 64)
        phase = {"legendre": [(2 * k + 1) * g ** k for k in range(n + 1)]}
        dist = {"power": [0] * rng.randint(0, 32) + [1]}
    else:
        np_, nd = rng.randint(0, 64), rng.randint(0, 64)
        phase = {"legendre": [1.0] + [rng.uniform(-1, 1) * 0.8 ** k for k in range(1, np_ + 1)]}
        dist = {"legendre": [rng.uniform(0, 1) * 0.9 ** k for k in range(nd + 1)]}
    axis = unit(rng)
    return {"eye": eye, "dir": d, "t0": t0, "t1": t1,
            "light": {"position": light, "axis": axis, "distribution": dist},
            "medium": {"sigma_s": sigma_s, "sigma_a": sigma_t - sigma_s, "phase": phase}}


def run(cmd, stdin=None):
    return subprocess.run(cmd, input=stdin, capture_output=True, text=True, check=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--haze", default="build/haze")
    ap.add_argument("--count", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--write-table", help="also write the calibration table (JSON lines) here")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    queries = [random_query(rng) for _ in range(args.count)]
    for i, q in enumerate(queries):
        q["id"] = f"cal-{i:05d}"
    out = run([args.haze, "airlight"], "\n".join(json.dumps(q) for q in queries) + "\n")
    rows = []
    for q, line in zip(queries, out.stdout.splitlines()):
        r = json.loads(line)
        if "error" in r:
            sys.exit(f"calibrate_graded: {r['error']}")
        q = dict(q)
        q["L_ref"], q["B"] = r["L"], r["bound"]
        q["light"] = dict(q["light"], intensity=1.0)
        rows.append(q)
    if args.write_table:
        with open(args.write_table, "w") as f:
            for q in rows:
                f.write(json.dumps(q) + "\n")
    with tempfile.TemporaryDirectory() as tmp:
        table = os.path.join(tmp, "calibration.jsonl")
        with open(table, "w") as f:
            for q in rows:
                f.write(json.dumps(q) + "\n")
        grid = [round(0.5 + 0.1 * k, 2) for k in range(0, 96)]
        kinds = ("near", "middle", "far")
        worst = {kind: {} for kind in kinds}
        csv = os.path.join(tmp, "s.csv")
        for ki, kind in enumerate(kinds):
            # This kind's multiplier swept, the other kinds at 12 (integrated to ~1e-14).
            def name(m):
                ms = ["12"] * 3
                ms[ki] = str(m)
                return "graded-m:" + "/".join(ms)
            r = run([args.haze, "study", "--table", table, "--methods", ",".join(name(m) for m in grid),
                     "--min-ns", "1", "--csv", csv])
            if r.returncode != 0:
                sys.exit(r.stderr)
            with open(csv) as f:
                next(f)
                for line in f:
                    p = line.split(",")
                    m = float(p[1].split("/")[ki])
                    worst[kind][m] = max(worst[kind].get(m, 0.0), float(p[14]))
    print("multiplier  worst mixed error over", len(rows), "calibration segments, per panel kind (near, middle, far)")
    for m in grid:
        print(f"{m:6.2f}  " + "  ".join(f"{worst[k][m]:.2e}" for k in kinds))
    print("\ntolerance  smallest multipliers (near/middle/far) beyond which every larger one meets a quarter of it")
    for tol in (1e-3, 1e-6, 1e-9, 1e-12):
        goal = tol / 4
        picks = []
        for kind in kinds:
            pick = None
            for m in reversed(grid):
                if worst[kind][m] <= goal:
                    pick = m
                else:
                    break
            picks.append(pick)
        print(f"{tol:.0e}  " + "/".join(str(p) for p in picks))


if __name__ == "__main__":
    main()
