#!/usr/bin/python3
"""Plots `haze bench order --csv` output: ns per segment against total order.

Usage: /usr/bin/python3 tools/plot_bench_order.py docs/bench/order.csv docs/bench/order.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    rows = list(csv.DictReader(open(src)))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for method, style in (("closed-form", "o-"), ("paper", "s--")):
        pts = [(int(r["total_order"]), float(r["ns_segment"]), float(r["ns_evaluate"]),
                float(r["ns_single"]) if r.get("ns_single") else None) for r in rows
               if r["method"] == method]
        if not pts:
            continue
        if all(p[3] is not None for p in pts):
            ax.plot([p[0] for p in pts], [p[3] for p in pts], style, color="C3" if method == "closed-form" else "C4",
                    label=f"{method}: one segment alone (prepare + its interval)")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=f"{method}: prepare + one of 64 intervals")
        ax.plot([p[0] for p in pts], [p[2] for p in pts], style, alpha=0.45,
                label=f"{method}: each further interval")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("total order (phase + light)")
    ax.set_ylabel("ns per segment, one thread")
    ax.set_title("haze bench order")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
