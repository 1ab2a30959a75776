#!/usr/bin/env python3
"""Plots of bench_wavelet_compression's CSV (thesis Figs. 7.2-7.4 and 7.11 analogues).

usage: plot_wavelet_bench.py BENCH.csv OUTDIR
writes OUTDIR/wavelet_error_vs_compression.png, OUTDIR/wavelet_time_vs_error.png and
OUTDIR/wavelet_time_vs_nnz.png
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def label(ax, title, xlabel, ylabel):
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)


def panels(n):
    """Figure and axes for n models, three per row; the unused axes are hidden."""
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.9 * rows), squeeze=False)
    flat = [a for row in axes for a in row]
    for a in flat[n:]:
        a.set_visible(False)
    return fig, flat[:n]


def finish(fig, axes, path):
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    out = sys.argv[2]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["model"], r["basis"])].append(r)
    models = sorted({r["model"] for r in rows}, key=lambda m: (len(m), m))
    # one colour per basis in every panel, so that the first panel's legend holds for all
    styles = {"lifted linear": "o-", "unlifted linear": "o--", "lifted butterfly": "s-", "unlifted butterfly": "s--",
              "lifted linear (base thresholded)": "^:"}
    colors = {"lifted linear": "C0", "unlifted linear": "C1", "lifted butterfly": "C2", "unlifted butterfly": "C3",
              "lifted linear (base thresholded)": "C4"}

    fig, axes = panels(len(models))
    for ax, m in zip(axes, models):
        for basis, st in styles.items():
            g = groups.get((m, basis))
            if not g:
                continue
            ax.loglog([float(r["compression"]) for r in g], [float(r["rms"]) for r in g], st, color=colors[basis],
                      label=basis + " RMS")
            ax.loglog([float(r["compression"]) for r in g], [float(r["max"]) for r in g], st, color=colors[basis],
                      alpha=0.35, label=basis + " MAX")
        label(ax, m, "compression (dense blocks / nonzero blocks)", "relative error (7.1, 7.2)")
    finish(fig, axes, out + "/wavelet_error_vs_compression.png")

    fig, axes = panels(len(models))
    for ax, m in zip(axes, models):
        dense = None
        for basis, st in styles.items():
            g = groups.get((m, basis))
            if not g:
                continue
            ax.semilogx([float(r["rms"]) for r in g], [float(r["fast_us_per_gf"]) for r in g], st, color=colors[basis],
                        label=basis)
            dense = sum(float(r["dense_us_per_gf"]) for r in g) / len(g)
        if dense is not None:
            ax.axhline(dense, color="k", lw=1, label="dense summation")
        label(ax, m, "RMS error (7.1)", "summation time per scalar GF column [us]")
    finish(fig, axes, out + "/wavelet_time_vs_error.png")

    fig, ax = plt.subplots(figsize=(5, 3.8))
    for m in models:
        g = groups.get((m, "lifted linear"))
        if not g:
            continue
        ax.plot([float(r["nnz_per_column"]) for r in g], [float(r["fast_us_per_gf"]) for r in g], "o-", label=m)
        ax.axhline(sum(float(r["dense_us_per_gf"]) for r in g) / len(g), ls=":", lw=1, color=ax.lines[-1].get_color())
    ax.set_xlabel("nonzero 3x3 blocks per wavelet GF")
    ax.set_ylabel("fast summation time per GF [us]")
    ax.set_title("lifted linear (dotted: dense summation)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out + "/wavelet_time_vs_nnz.png", dpi=110)


if __name__ == "__main__":
    main()
