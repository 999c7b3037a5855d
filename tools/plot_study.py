#!/usr/bin/python3
"""Charts and tables from a `haze study` CSV (the CSV is the source of truth).

    /usr/bin/python3 tools/plot_study.py STUDY.csv[.gz] OUT_DIR [--typical gauss:32,raymarch:256,taylor:4,taylor:6,...]

Writes into OUT_DIR, as PNG and SVG:
  pareto_<mode>.*      worst-case and median mixed error against median ns per segment, one
                       curve per method (its count swept), for modes isotropic, rayleigh, spot,
                       light_ball, high_order and all rows (a method that ran on fewer than half
                       of a mode's rows, e.g. sun2005 outside the isotropic mode, is left out and
                       named under the chart);
  stability_H_order.*  per method at a typical setting: log10 of the worst mixed error in each
                       cell of (H = σt·h, total order), NaN/Inf and negative results marked;
  stability_geometry.* the same over (h / segment length, segment length);
and the markdown tables summary.md (the fastest setting of each method that reaches a worst
mixed error of 1e-3, 1e-6, 1e-10 per mode) and failures.md (rows with error > 1e-3, NaN/Inf,
negative, per method at its typical setting, with the cases they come from).
Uses numpy and matplotlib from Debian (python3-numpy, python3-matplotlib).
"""
import argparse
import collections
import csv
import gzip
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MODES = ["isotropic", "rayleigh", "spot", "light_ball", "high_order", "all"]
TYPICAL = {  # method -> the settings shown in the stability maps and the failure table
    "closed-form": ["0"],
    "paper": ["0"],
    "gauss": ["32"],
    "raymarch": ["256"],
    "raymarch-angle": ["256"],
    "mc-equiangular": ["1024"],
    "mc-distance": ["1024"],
    "mc-mis": ["1024"],
    "sun2005": ["512"],
    "taylor": ["4", "6"],
    "graded": ["1e-6"],
    "gk": ["1e-6"],
    "auto": ["1e-6"],
}
# A method that ran on fewer than this fraction of a mode's rows (sun2005: isotropic rows only;
# paper: total order <= its cap) is left out of that mode's chart; above it, the legend says
# how many rows it covers.
MIN_COVERAGE = 0.5
FLOOR = 1e-17  # errors of exactly 0 are drawn here
STYLE = {
    # closed-form: full precision (param 0, drawn first) and then closed-form:TOL, one curve.
    "closed-form": dict(color="black", marker="*", ms=12, lw=2),
    "paper": dict(color="grey", marker="X", ms=9, lw=0),
    "gauss": dict(color="tab:blue", marker="o"),
    "raymarch": dict(color="tab:orange", marker="s"),
    "raymarch-angle": dict(color="tab:red", marker="D"),
    "mc-equiangular": dict(color="tab:green", marker="^"),
    "mc-distance": dict(color="tab:olive", marker="v"),
    "mc-mis": dict(color="tab:purple", marker="P"),
    "sun2005": dict(color="tab:brown", marker="h"),
    "taylor": dict(color="tab:pink", marker="p"),
    "graded": dict(color="tab:cyan", marker="d", lw=2.5),
    "gk": dict(color="tab:gray", marker="<", lw=2.5),
    "auto": dict(color="tab:red", marker="*", ms=9, lw=2.5, ls="--"),
}


def load(path):
    """The study CSV, plain or gzip-compressed (docs/study/study.csv.gz)."""
    rows = []
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        for r in csv.DictReader(f):
            r["err"] = float(r["mixed_error"]) if r["flag"] not in ("nan", "inf") else math.inf
            r["ns_f"] = float(r["ns"])
            r["H_f"] = float(r["H"])
            r["order_i"] = int(r["order"])
            r["hl_f"] = float(r["h_over_len"])
            r["len_f"] = math.inf if r["seg_len"] == "inf" else float(r["seg_len"])
            rows.append(r)
    return rows


def settings(rows):
    """{(method, param): [rows]} in CSV order."""
    out = collections.OrderedDict()
    for r in rows:
        out.setdefault((r["method"], r["param"]), []).append(r)
    return out


def in_mode(r, mode):
    return mode == "all" or r["mode"] == mode


def stats(rs):
    e = np.array([r["err"] for r in rs])
    ns = np.array([r["ns_f"] for r in rs])
    return dict(worst=float(np.max(e)), median=float(np.median(e)), ns=float(np.median(ns)),
                mean_ns=float(np.mean(ns)), n=len(rs))


def save(fig, out, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=110, bbox_inches="tight")
    plt.close(fig)


def mode_sizes(rows):
    """{mode: number of distinct rows (ids) of the mode over all settings}."""
    ids = collections.defaultdict(set)
    for r in rows:
        for mode in MODES:
            if in_mode(r, mode):
                ids[mode].add(r["id"])
    return {m: len(v) for m, v in ids.items()}


def pareto(rows, out):
    sets = settings(rows)
    methods = list(dict.fromkeys(m for m, _ in sets))
    sizes = mode_sizes(rows)
    table = {}
    for mode in MODES:
        fig, axes = plt.subplots(1, 2, figsize=(14.5, 5.2), sharex=True, layout="constrained")
        n_rows = sizes.get(mode, 0)
        left_out = []
        for m in methods:
            pts = []
            for (mm, p), rs in sets.items():
                if mm != m:
                    continue
                sel = [r for r in rs if in_mode(r, mode)]
                if sel:
                    s = stats(sel)
                    pts.append((float(p), s))  # a count, or a tolerance (graded, gk)
                    table[(mode, m, p)] = s
            if not pts:
                continue
            covered = max(s["n"] for _, s in pts)
            if covered < MIN_COVERAGE * n_rows:
                left_out.append(f"{m} ({covered} of {n_rows} rows)")
                continue
            label = m if covered == n_rows else f"{m} ({covered} of {n_rows} rows)"
            pts.sort(key=lambda x: x[0])
            st = dict(STYLE.get(m, {}))
            lw = st.pop("lw", 1.5)
            for ax, key in zip(axes, ("worst", "median")):
                x = [s["ns"] for _, s in pts]
                y = [min(max(s[key], FLOOR), 1e3) for _, s in pts]
                ax.plot(x, y, label=label, lw=lw, **st)
                if len(pts) > 1:
                    for (p, s), xx, yy in zip(pts, x, y):
                        if p in (pts[0][0], pts[-1][0]):
                            ax.annotate(f"{p:g}", (xx, yy), fontsize=7, xytext=(3, 3), textcoords="offset points")
        for ax, key in zip(axes, ("worst", "median")):
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylim(FLOOR / 3, 3e3)
            ax.axhline(1e-6, color="k", lw=0.5, ls=":")
            ax.axhline(1e-3, color="k", lw=0.5, ls="--")
            ax.set_xlabel("median ns per segment (prepare + evaluate, one thread)")
            ax.set_ylabel(f"{key} mixed error")
            ax.set_title(f"{mode}: {key} mixed error ({n_rows} segments)" if n_rows else f"{mode}: no rows")
            ax.grid(True, which="major", alpha=0.3)
        if n_rows:
            axes[1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        if left_out:
            fig.text(0.5, -0.02, "not shown (too few rows of this mode): " + ", ".join(left_out),
                     ha="center", fontsize=8)
        save(fig, out, f"pareto_{mode}")
    return table, sizes


def summary_md(table, sizes, out):
    lines = ["# Fastest setting reaching a worst-case mixed error", "",
             "Per mode and method: the setting with the lowest median ns whose worst mixed error over the "
             "mode's rows is at most the target (median / mean ns per segment; N is the count or, for "
             "graded, gk, auto and closed-form:TOL, the requested tolerance, 0 for the closed form at full precision; — if none in the sweep). Timings from one run. "
             "A method that ran on only part of a mode's rows (sun2005: isotropic rows; paper: total "
             "order within its cap) is marked with the rows it covers, or left blank (·) below half.", ""]
    methods = list(dict.fromkeys(m for (_, m, _) in table))
    for target in (1e-3, 1e-6, 1e-9, 1e-10, 1e-12):
        lines += [f"## worst mixed error ≤ {target:g}", "",
                  "| mode | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
        for mode in MODES:
            cells = []
            for m in methods:
                best = None
                covered = max([s["n"] for (mo, mm, _), s in table.items() if mo == mode and mm == m] or [0])
                total = sizes.get(mode, 0)
                if covered < MIN_COVERAGE * total:
                    cells.append("·")
                    continue
                for (mo, mm, p), s in table.items():
                    if mo == mode and mm == m and s["worst"] <= target:
                        if best is None or s["ns"] < best[1]:
                            best = (p, s["ns"])
                mean = None if best is None else table[(mode, m, best[0])]["mean_ns"]
                cell = "—" if best is None else (f"{best[1]:.0f} / {mean:.0f} ns" + ("" if best[0] == "0" else f" (N={best[0]})"))
                if covered < total:
                    cell += f" [{covered}/{total} rows]"
                cells.append(cell)
            lines.append(f"| {mode} | " + " | ".join(cells) + " |")
        lines.append("")
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(lines))


def typical_sets(rows, typical):
    sets = settings(rows)
    chosen = []
    for m, ps in typical.items():
        for p in ps:
            if (m, p) in sets:
                chosen.append((m, p, sets[(m, p)]))
    return chosen


def log_bins(lo, hi):
    """Edges and labels: 0, below 1e{lo}, one bin per decade 1e{lo}..1e{hi} (the last open), inf."""
    edges = [-math.inf, 1e-300] + [10.0 ** k for k in range(lo, hi + 1)] + [1e300, math.inf]
    ticks = ["0", f"<1e{lo}"] + [f"1e{k}" for k in range(lo, hi)] + [f"≥1e{hi}", "inf"]
    return edges, ticks


def heatmaps(rows, out, typical, name, xkey, ykey, xbins, ybins, xlabel, ylabel, xticks, yticks):
    chosen = typical_sets(rows, typical)
    if not chosen:
        return
    ncol = 4
    nrow = math.ceil(len(chosen) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 4.0 * nrow), squeeze=False, layout="constrained")
    im = None
    for ax, (m, p, rs) in zip(axes.flat, chosen):
        nx, ny = len(xbins) - 1, len(ybins) - 1
        worst = np.full((ny, nx), np.nan)
        bad_nan = np.zeros((ny, nx), bool)
        bad_neg = np.zeros((ny, nx), bool)
        for r in rs:
            ix = int(np.clip(np.searchsorted(xbins, xkey(r), side="right") - 1, 0, nx - 1))
            iy = int(np.clip(np.searchsorted(ybins, ykey(r), side="right") - 1, 0, ny - 1))
            e = r["err"]
            if r["flag"] in ("nan", "inf"):
                bad_nan[iy, ix] = True
                continue
            if r["flag"] == "negative":
                bad_neg[iy, ix] = True
            v = math.log10(max(e, FLOOR))
            worst[iy, ix] = v if np.isnan(worst[iy, ix]) else max(worst[iy, ix], v)
        im = ax.imshow(worst, origin="lower", aspect="auto", cmap="viridis", vmin=-17, vmax=1,
                       extent=(0, nx, 0, ny))
        for iy in range(ny):
            for ix in range(nx):
                if bad_nan[iy, ix]:
                    ax.text(ix + 0.5, iy + 0.5, "NaN", ha="center", va="center", color="red", fontsize=7)
                elif bad_neg[iy, ix]:
                    ax.text(ix + 0.5, iy + 0.5, "−", ha="center", va="center", color="magenta", fontsize=14,
                            fontweight="bold")
                elif not np.isnan(worst[iy, ix]) and worst[iy, ix] > -3:
                    ax.text(ix + 0.5, iy + 0.5, "×", ha="center", va="center", color="white", fontsize=9)
        ax.set_xticks(np.arange(nx) + 0.5, xticks, fontsize=6, rotation=45)
        ax.set_yticks(np.arange(ny) + 0.5, yticks, fontsize=6)
        label = m if p == "0" else f"{m}:{p}"
        ax.set_title(label, fontsize=9)
        ax.set_xlabel(xlabel, fontsize=7)
        ax.set_ylabel(ylabel, fontsize=7)
    for ax in list(axes.flat)[len(chosen):]:
        ax.axis("off")
    fig.colorbar(im, ax=axes, shrink=0.8, label="log10 worst mixed error in cell (× : > 1e-3, − : negative, NaN)")
    save(fig, out, name)


def failures_md(rows, out, typical):
    lines = ["# Where each method fails (typical setting)", "",
             "Rows with mixed error > 1e-3, NaN/Inf, or negative (L < -1e-12·B with L_ref ≥ 0), "
             "and the stress cases that contribute most of the > 1e-3 rows.", "",
             "| method | rows | > 1e-3 | NaN/Inf | negative | worst | top cases (> 1e-3) |", "|---|---|---|---|---|---|---|"]
    for m, p, rs in typical_sets(rows, typical):
        big = [r for r in rs if not (r["err"] <= 1e-3)]
        nan = sum(r["flag"] in ("nan", "inf") for r in rs)
        neg = sum(r["flag"] == "negative" for r in rs)
        top = collections.Counter(r["case"] for r in big).most_common(4)
        worst = max(r["err"] for r in rs)
        label = m if p == "0" else f"{m}:{p}"
        lines.append(f"| {label} | {len(rs)} | {len(big)} | {nan} | {neg} | {worst:.1e} | "
                     + ", ".join(f"{c} {n}" for c, n in top) + " |")
    with open(os.path.join(out, "failures.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("out_dir")
    ap.add_argument("--typical", default="",
                    help="comma list of method:N overriding the typical settings (repeat a method for several)")
    a = ap.parse_args()
    typical = {m: list(p) for m, p in TYPICAL.items()}
    overridden = set()
    for item in filter(None, a.typical.split(",")):
        m, _, p = item.partition(":")
        if m not in overridden:
            typical[m] = []
            overridden.add(m)
        typical[m].append(p or "0")
    os.makedirs(a.out_dir, exist_ok=True)
    rows = load(a.csv)
    table, sizes = pareto(rows, a.out_dir)
    summary_md(table, sizes, a.out_dir)
    hbins, hticks = log_bins(-8, 3)
    obins = [0, 1, 3, 5, 9, 13, 17, 25, 33, 65, 1000]
    oticks = ["0", "1-2", "3-4", "5-8", "9-12", "13-16", "17-24", "25-32", "33-64", "65+"]
    heatmaps(rows, a.out_dir, typical, "stability_H_order", lambda r: r["H_f"], lambda r: r["order_i"],
             hbins, obins, "H = σt·h (decade lower edge)", "total order", hticks, oticks)
    lbins, lticks = log_bins(-3, 2)
    rbins, rticks = log_bins(-5, 3)
    heatmaps(rows, a.out_dir, typical, "stability_geometry", lambda r: r["len_f"], lambda r: r["hl_f"],
             lbins, rbins, "segment length (decade lower edge)", "h / segment length (0: infinite segment)",
             lticks, rticks)
    failures_md(rows, a.out_dir, typical)
    print(f"wrote charts and tables to {a.out_dir}")


if __name__ == "__main__":
    main()
