#!/usr/bin/env python3
"""Report of the benchmark suite (scripts/run_benchmarks.sh): reads what the benches
left in RAW (runs.csv, each bench's stdout NAME.log and its CSV files) and writes into
OUT one Markdown page per bench (its tables, verbatim) with its PNG plots, and the
results document RESULTS (headline numbers, ratios against the thesis's Tables 7.1-7.7
and against the fair FEM baseline, the commands). Every number in them is read from
RAW; the only constants are the thesis's published figures, quoted as such.

A new bench needs nothing here to appear (its Markdown output is copied); to plot its
CSV, add a function decorated with @plotter("bench_name").
"""
import argparse
import csv
import math
import os
import sys
import subprocess
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLOTTERS = {}


def plotter(bench):
    def reg(f):
        PLOTTERS[bench] = f
        return f
    return reg


def read_csv(raw, name):
    path = os.path.join(raw, name + ".csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fl(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def first_number(cell):
    m = re.search(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?", cell or "")
    return float(m.group(0)) if m else float("nan")


def md_tables(text):
    """Markdown tables in `text`: a list of (header cells, rows of cells)."""
    tables, cur = [], None
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("|") and s.endswith("|"):
            cells = [c.strip() for c in s[1:-1].split("|")]
            if cur is None:
                cur = (cells, [])
            elif all(re.fullmatch(r":?-+:?", c) for c in cells if c):
                continue
            else:
                cur[1].append(cells)
        else:
            if cur is not None:
                tables.append(cur)
            cur = None
    if cur is not None:
        tables.append(cur)
    return tables


def find_table(text, header_part):
    for h, rows in md_tables(text):
        if any(header_part in c for c in h):
            return h, rows
    return None, []


def col(h, part):
    for i, c in enumerate(h):
        if part in c:
            return i
    return None


def slope(x, y, last=None):
    """Least-squares slope of log y against log x (over the `last` largest x if given)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if last:
        order = np.argsort(x)[-last:]
        x, y = x[order], y[order]
    if len(x) < 2:
        return float("nan")
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


# Slopes the algorithms predict (thesis 2.2-2.3; precompute: n^3 dense BEM LU and one
# solve per column; FEM: sparse solves, between n^1.5 and n^2), for the results table.
EXPECTED = {"Schur precompute time": "up to 3 (the sparse factor, then the dense O(k^3) inverse of the k ~ 3n kept DOFs)",
            "precompute time": "BEM 2-3, FEM 1.5-2", "peak memory": "2 (dense GFs)",
            "model file size": "2", "dense summation": "1", "fresh factorisation": "3",
            "single-vertex update": "2", "inverse FWT's share": "below 1 (the O(n) inverse FWT does not grow with nnz)",
            "fast summation, all": "1 (thesis Fig. 7.11: time ~ nnz)",
            "fast summation, eps": "below 1 (nnz per column grows slower than n)"}


def expected(cost):
    for k, v in EXPECTED.items():
        if k in cost:
            return v
    return ""


def slope_row(lines, cost, var, x, y):
    """Appends a Markdown row (all points, largest three) and returns the all-points slope."""
    k, k3 = slope(x, y), slope(x, y, 3)
    lines.append("| %s | %s | %.2f | %.2f | %s |" % (cost, var, k, k3, expected(cost)))
    return k


def label_axes(axes, xlabels, ylabel, fontsize):
    for ax, x in zip(axes, xlabels):
        ax.set_xlabel(x)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=fontsize)


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return name


# ---------------------------------------------------------------------------- plots


@plotter("bench_stability")
def plot_stability(raw, out):
    pngs, md = [], ""
    rss = read_csv(raw, "stability_rss")
    if rss:
        fig, ax = plt.subplots(figsize=(7, 4))
        for run in sorted({r["run"] for r in rss}):
            rows = [r for r in rss if r["run"] == run]
            last = max(fl(r["step"]) for r in rows)
            ax.plot([fl(r["step"]) / last for r in rows], [fl(r["rss_mib"]) for r in rows], marker=".",
                    label="%s (%d steps)" % (run, last))
        ax.set_xlabel("fraction of the run")
        ax.set_ylabel("resident memory [MiB]")
        ax.set_title("RSS sampled over the stress runs")
        ax.legend()
        pngs.append(save(fig, out, "stability_rss.png"))
    walk = read_csv(raw, "stability_walk")
    if walk:
        fig, ax = plt.subplots(figsize=(7, 4))
        for path in sorted({r["path"] for r in walk}):
            rows = [r for r in walk if r["path"] == path]
            x = [fl(r["step"]) for r in rows]
            ax.semilogy(x, [max(fl(r["max_residual"]), 1e-18) for r in rows], marker="o",
                        label=path + ": max drift residual")
            ax.semilogy(x, [max(fl(r["err_vs_fresh"]), 1e-18) for r in rows], marker="x",
                        label=path + ": vs fresh inverse")
            ax.semilogy(x, [fl(r["err_u_vs_direct"]) for r in rows], marker="s", label=path + ": u vs direct FEM")
        ax.axhline(1e-9, color="k", ls="--", lw=0.8)
        ax.axhline(1e-5, color="grey", ls=":", lw=0.8)
        ax.set_xlabel("contact-set change")
        ax.set_ylabel("relative error / residual")
        ax.set_title("drift over the random walk (bounds 1e-9 and 1e-5 dashed)")
        ax.legend(fontsize=7)
        pngs.append(save(fig, out, "stability_drift.png"))
    return pngs, md


@plotter("bench_haptic_latency")
def plot_latency(raw, out):
    hist = read_csv(raw, "haptic_latency_hist")
    if not hist:
        return [], ""
    models = sorted({r["model"] for r in hist})
    fig, axes = plt.subplots(1, len(models), figsize=(6 * len(models), 4), squeeze=False)
    for ax, model in zip(axes[0], models):
        for key in sorted({(r["representation"], int(r["s"])) for r in hist if r["model"] == model},
                          key=lambda k: (k[0], k[1])):
            rows = [r for r in hist if r["model"] == model and (r["representation"], int(r["s"])) == key]
            lo = [fl(r["bin_lo_us"]) for r in rows] + [fl(rows[-1]["bin_hi_us"])]
            ax.stairs([fl(r["count"]) for r in rows], lo, label="%s, s = %d" % key)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("haptic step time [us]")
        ax.set_ylabel("steps")
        ax.set_title(model + " (graphics thread running)")
        ax.legend()
    return [save(fig, out, "haptic_latency_hist.png")], ""


@plotter("bench_scaling")
def plot_scaling(raw, out):
    pngs, lines = [], ["", "Fitted log-log slopes (least squares over all points shown, and over the three "
                       "largest, nearer the asymptotic regime):", "",
                       "| cost | variable | slope (all) | slope (largest 3) | expected |", "|---|---|---|---|---|"]
    pre = read_csv(raw, "scaling_precompute")
    if pre:
        fig, axes = plt.subplots(1, 3, figsize=(15, 4))
        # FEM by each column method ("fem solves", "fem schur", "fem forward"), BEM
        for method in ("fem solves", "fem schur", "fem forward", "bem"):
            rows = sorted([r for r in pre if r["method"] == method], key=lambda r: fl(r["n"]))
            if not rows:
                continue
            n = [fl(r["n"]) for r in rows]
            name = method.upper().replace("SOLVES", "solves").replace("SCHUR", "Schur").replace("FORWARD", "forward")
            for ax, key, what in ((axes[0], "seconds", "precompute time"), (axes[1], "peak_mib", "peak memory")):
                y = [fl(r[key]) for r in rows]
                k = slope_row(lines, "%s %s" % (name, what), "n", n, y)
                ax.loglog(n, y, marker="o", label="%s (slope %.2f)" % (name, k))
            if method == "fem schur":  # the same file by either method
                y = [fl(r["file_mib"]) for r in rows]
                k = slope_row(lines, "model file size", "n", n, y)
                axes[2].loglog(n, y, marker="o", label="float32 model file (slope %.2f)" % k)
        for ax, t in zip(axes, ("precompute time [s]", "peak memory [MiB]", "model file [MiB]")):
            ax.set_xlabel("vertices n")
            ax.set_ylabel(t)
            ax.legend()
        pngs.append(save(fig, out, "scaling_precompute.png"))
    summ = read_csv(raw, "scaling_summation")
    if summ:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for s in sorted({int(r["s"]) for r in summ}):
            rows = sorted([r for r in summ if int(r["s"]) == s], key=lambda r: fl(r["n"]))
            n, y = [fl(r["n"]) for r in rows], [fl(r["median_us"]) for r in rows]
            k = slope_row(lines, "dense summation, s = %d" % s, "n", n, y)
            axes[0].loglog(n, y, marker="o", label="s = %d (slope %.2f)" % (s, k))
        for model in sorted({r["model"] for r in summ}, key=lambda m: fl(next(r["n"] for r in summ if r["model"] == m))):
            rows = sorted([r for r in summ if r["model"] == model], key=lambda r: int(r["s"]))
            s, y = [fl(r["s"]) for r in rows], [fl(r["median_us"]) for r in rows]
            k = slope_row(lines, "dense summation, %s" % model, "s", s, y)
            axes[1].loglog(s, y, marker="o", label="%s, n = %s (slope %.2f)" % (model, rows[0]["n"], k))
        label_axes(axes, ("vertices n", "constrained vertices s"), "full deformation sum [us]", 8)
        pngs.append(save(fig, out, "scaling_summation.png"))
    cap = read_csv(raw, "scaling_capacitance")
    if cap:
        fig, ax = plt.subplots(figsize=(6, 4))
        s = [fl(r["s"]) for r in cap]
        for key, what in (("fresh_median_us", "fresh factorisation"), ("update_median_us", "single-vertex update")):
            y = [fl(r[key]) for r in cap]
            k = slope_row(lines, "capacitance %s" % what, "s", s, y)
            ax.loglog(s, y, marker="o", label="%s (slope %.2f)" % (what, k))
        ax.set_xlabel("constrained vertices s")
        ax.set_ylabel("time [us]")
        ax.set_title("%s (n = %s)" % (cap[0]["model"], cap[0]["n"]))
        ax.legend()
        pngs.append(save(fig, out, "scaling_capacitance.png"))
    fs = read_csv(raw, "scaling_fast_summation")
    if fs:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        models = sorted({r["model"] for r in fs}, key=lambda m: fl(next(r["n"] for r in fs if r["model"] == m)))
        dense = [next(r for r in fs if r["model"] == m) for m in models]  # one dense sum per model (first eps)
        n, y = [fl(r["n"]) for r in dense], [fl(r["dense_median_us"]) for r in dense]
        k = slope_row(lines, "dense summation of the same 60 GF columns", "n", n, y)
        axes[0].loglog(n, y, "k-o", label="dense (slope %.2f)" % k)
        for eps in sorted({fl(r["eps"]) for r in fs}):
            rows = sorted([r for r in fs if fl(r["eps"]) == eps], key=lambda r: fl(r["n"]))
            n, y = [fl(r["n"]) for r in rows], [fl(r["fast_median_us"]) for r in rows]
            k = slope_row(lines, "fast summation, eps = %g" % eps, "n", n, y)
            axes[0].loglog(n, y, marker="s", ls="--", label="fast, eps = %g (slope %.2f)" % (eps, k))
        key = "sparse_us" if "sparse_us" in fs[0] else "fast_median_us"
        for m in models:
            rows = sorted([r for r in fs if r["model"] == m], key=lambda r: fl(r["nnz_per_column"]))
            axes[1].loglog([fl(r["nnz_per_column"]) for r in rows], [fl(r[key]) for r in rows],
                           marker="s", label="%s, n = %s" % (m, rows[0]["n"]))
        x = [fl(r["nnz_per_column"]) for r in fs]
        k = slope_row(lines, "fast summation, all models and eps (with the inverse FWT's share)",
                      "nonzero blocks per column", x, [fl(r["fast_median_us"]) for r in fs])
        k = slope_row(lines, "fast summation, all models and eps (wavelet-domain sum alone)",
                      "nonzero blocks per column", x, [fl(r[key]) for r in fs])
        axes[1].set_title("wavelet-domain sum (without the inverse FWT) vs nnz: slope %.2f" % k)
        label_axes(axes, ("vertices n", "nonzero wavelet blocks per GF column"), "time per GF summed [us]", 7)
        axes[1].set_ylabel("wavelet-domain sum per GF [us]")
        pngs.append(save(fig, out, "scaling_fast_summation.png"))
    return pngs, "\n".join(lines) + "\n"


@plotter("bench_fem_baseline")
def plot_baseline(raw, out):
    rows = read_csv(raw, "fem_baseline")
    if not rows:
        return [], ""
    models = list(dict.fromkeys(r["model"] for r in rows))
    fig, axes = plt.subplots(1, len(models), figsize=(6 * len(models), 4.5), squeeze=False, sharey=True)
    keys = (("naive_ms", 1, "naive FEM re-solve"), ("fair_ms", 1, "fair FEM (kept factor, Schur)"),
            ("fair_reuse_ms", 1, "fair FEM + column reuse"), ("whole_step_ms", 1, "CMA whole step"),
            ("cma_frame_ms", 1, "CMA same BVP"),
            ("cap_force_us", 1e-3, "force from C^-1"), ("haptic_buffer_us", 1e-3, "buffer evaluation"))
    for ax, model in zip(axes[0], models):
        mrows = [r for r in rows if r["model"] == model]
        w = 0.8 / len(mrows)
        for i, r in enumerate(mrows):
            ax.bar(np.arange(len(keys)) + i * w, [fl(r[k]) * f for k, f, _ in keys], w,
                   label="%s (max err u %s)" % (r["representation"], g(fl(r["max_err_u"]), 2)))
        ax.set_xticks(np.arange(len(keys)) + 0.4 - w / 2)
        ax.set_xticklabels([t for _, _, t in keys], fontsize=7, rotation=15)
        ax.set_yscale("log")
        ax.set_title("%s, n = %s" % (model, mrows[0]["vertices"]))
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("time per frame / per evaluation [ms]")
    return [save(fig, out, "fem_baseline.png")], ""


def time_vs_error(raw):
    """Run time against error: the wavelet curves of bench_wavelet_compression and the
    constraint levels of bench_hierarchical_levels (the same run), as (figure, table lines)."""
    hier = read_csv(raw, "hierarchical_levels")
    wav = read_csv(raw, "wavelet_compression")
    if not hier and not wav:
        return None, []
    model = hier[0]["model"] if hier else None
    wrows = [r for r in wav if r["model"] == model] or wav
    wmodel = (wrows[0]["model"] if model else "all models") if wrows else "not run"
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    lines = ["Wavelet GFs (bench_wavelet_compression, %s, BEM GFs): fast-summation time per GF summed against the "
             "full-deformation error (max-norm) of the fast-summation CMA for s = 10 pushed vertices, against the "
             "dense CMA. Hierarchical constraint levels (bench_hierarchical_levels, %s, FEM GFs): capacitance "
             "set-up + solve of one smooth press against the RMS deformation error of the coarser constraints, "
             "against the finest level's point constraints." % (wmodel, model or "not run"), "",
             "| axis | variant | time | error |", "|---|---|---|---|"]
    for basis in dict.fromkeys(r["basis"] for r in wrows):
        rows = sorted([r for r in wrows if r["basis"] == basis], key=lambda r: fl(r["fast_us_per_gf"]))
        axes[0].loglog([fl(r["fast_us_per_gf"]) for r in rows], [max(fl(r["err_s10"]), 1e-12) for r in rows],
                       marker="o", label=basis)
        for r in rows:
            lines.append("| wavelet | %s, eps = %s | %s us/GF (dense %s) | %s |" % (
                basis, r["eps"], g(fl(r["fast_us_per_gf"])), g(fl(r["dense_us_per_gf"])), g(fl(r["err_s10"]), 2)))
            if basis == wrows[0]["basis"]:
                axes[0].annotate("eps %s" % r["eps"], (fl(r["fast_us_per_gf"]), max(fl(r["err_s10"]), 1e-12)),
                                 fontsize=6)
    if wrows:
        d = float(np.median([fl(r["dense_us_per_gf"]) for r in wrows]))
        axes[0].axvline(d, color="k", ls="--", lw=0.8, label="dense summation (median %s us)" % g(d))
    axes[0].set_xlabel("fast-summation time per GF [us]")
    axes[0].set_ylabel("relative deformation error")
    axes[0].set_title("wavelet GFs, %s" % wmodel)
    axes[0].legend(fontsize=7)
    if hier:
        rows = [r for r in hier if fl(r["rms_err_u"]) > 0]
        axes[1].loglog([fl(r["solve_ms"]) for r in rows], [fl(r["rms_err_u"]) for r in rows], "s-",
                       label="coarser constraint levels")
        for r in rows:
            axes[1].annotate("level %s (s = %s)" % (r["level"], r["s"]), (fl(r["solve_ms"]), fl(r["rms_err_u"])),
                             fontsize=7)
        for r in hier:
            if fl(r["rms_err_u"]) == 0:
                axes[1].axvline(fl(r["solve_ms"]), color="k", ls="--", lw=0.8,
                                label="finest level %s, s = %s (reference)" % (r["level"], r["s"]))
            lines.append("| hierarchical level | level %s, s = %s | %s ms [%s, %s] | %s |" % (
                r["level"], r["s"], g(fl(r["solve_ms"])), g(fl(r["solve_p25_ms"])), g(fl(r["solve_p75_ms"])),
                g(fl(r["rms_err_u"]), 2)))
        axes[1].set_xlabel("capacitance set-up + solve [ms]")
        axes[1].set_title("hierarchical constraint levels, %s" % model)
        axes[1].legend(fontsize=7)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    return fig, lines


@plotter("bench_hierarchical_levels")
def plot_time_vs_error(raw, out):
    fig, lines = time_vs_error(raw)
    if fig is None:
        return [], ""
    TIME_VS_ERROR.extend(lines)
    return [save(fig, out, "time_vs_error.png")], "\nRun time against error (time_vs_error.png):\n\n" + \
        "\n".join(lines) + "\n"


TIME_VS_ERROR = []


@plotter("bench_skip")
def plot_skip(raw, out):
    rows = read_csv(raw, "skip")
    if not rows:
        return [], ""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    y = np.arange(len(rows))
    ax.barh(y, [max(fl(r["ratio"]), 1e-6) for r in rows])
    ax.set_yticks(y)
    ax.set_yticklabels([r["variant"].strip('"') for r in rows], fontsize=7)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel("time per frame / time with a mesh subscriber")
    ax.set_title("%s (%s vertices)" % (rows[0]["model"], rows[0]["vertices"]))
    return [save(fig, out, "skip.png")], ""


@plotter("bench_measured_estimation")
def plot_measured(raw, out):
    rows = read_csv(raw, "measured_estimation")
    if not rows:
        return [], ""

    def pick(variant, **fixed):
        return [r for r in rows if r["variant"].strip('"') == variant
                and all(fl(r[k]) == v for k, v in fixed.items())]

    fig, axes = plt.subplots(1, 4, figsize=(13, 3.2))
    panels = [("noise", dict(level=3, repeats=1, missing=0), "noise (fraction of force and peak displacement)"),
              ("repeats", dict(level=3, noise=0.03, missing=0), "presses per direction k"),
              ("missing", dict(level=3, repeats=1, noise=0.01), "fraction of markers lost"),
              ("level", dict(repeats=1, noise=0.01, missing=0), "probing level (finer: inferred)")]
    for ax, (x, fixed, label) in zip(axes, panels):
        for variant, style in (("plain", "o-"), ("reciprocal", "s--")):
            sel = sorted({fl(r[x]): r for r in pick(variant, **fixed)}.items())
            if len(sel) < 2:
                continue
            ax.plot([k for k, _ in sel], [fl(r["gf_rms_error"]) for _, r in sel], style, label=variant + " GF")
            ax.plot([k for k, _ in sel], [fl(r["poke_force_error"]) for _, r in sel], style, alpha=0.5,
                    label=variant + " poke force")
        if x == "repeats":
            sel = sorted({fl(r[x]): r for r in pick("plain", **fixed)}.items())
            if sel:
                k0, r0 = sel[0]
                ks = [k for k, _ in sel]
                ax.plot(ks, [fl(r0["gf_rms_error"]) * math.sqrt(k0 / k) for k in ks], "k:", label="1/sqrt(k)")
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("relative error against the FEM truth", fontsize=8)
    axes[0].legend(fontsize=6)
    axes[1].legend(fontsize=6)
    return [save(fig, out, "measured_estimation.png")], ""


# ---------------------------------------------------------------------------- results


THESIS_71 = {10: (0.54, 0.03, 0.38), 20: (2.7, 0.15, 0.74), 40: (19, 0.58, 1.7), 100: (310, 5.7, 5.7)}
THESIS_ADD1 = {20: 0.9, 40: 5.5, 100: 36}      # Tables 7.2-7.4: add one node to s2 - 1 [ms]
THESIS_DEL1 = {20: 1.1, 40: 6.1, 100: 37}      # delete one node from s2 + 1 [ms]
THESIS_77 = {642: (40 * 60, 0.33, "Rabbit3"), 2562: (9 * 3600, 1.3, "Rabbit4")}  # BEM precompute [s], Sim [ms]


def g(x, d=3):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else ("%.*g" % (d, x))


def results(raw, runs, logs, mode):
    L = ["# Results of the benchmark and stress suite", "",
         "Every number below was written by `scripts/bench_report.py` from the outputs of one run of%s" % rerun_note(raw),
         "", "```bash", "bash scripts/run_benchmarks.sh%s" % (" --quick" if mode == "quick" else ""), "```", "",
         "(mode: %s) on this project's 2-core machine; the per-bench tables and plots are in "
         "[docs/benchmarks/](benchmarks/). Only the thesis's figures (Java on a 450 MHz Pentium III, 2001) are "
         "quoted constants. Timings are medians over repetitions; ratios are from the same run." % mode, "",
         "| bench | command | status | wall time [s] |", "|---|---|---|---|"]
    for r in runs:
        L.append("| [%s](benchmarks/%s.md) | `%s %s` | %s | %s |" % (
            r["bench"], r["bench"], r["bench"], r["arguments"].strip('"').replace("OUT", "docs/benchmarks/raw"),
            "ok" if r["status"] == "0" else "FAILED (%s)" % r["status"], r["seconds"]))

    # -- peer baseline
    fb = read_csv(raw, "fem_baseline")
    L += ["", "## Peer baseline: a fair FEM (kept CHOLMOD factor + Schur complement) vs the CMA", ""]
    if fb:
        L += ["| model | n | GFs | s | fair FEM [ms] | fair FEM + column reuse [ms] | CMA whole step [ms] | "
              "speed-up vs fair | speed-up vs fair + reuse | CMA same BVP [ms] | same BVP: vs fair / vs fair + reuse | "
              "max rel. error u / force | naive re-solve [ms] | fair vs naive (u / force) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in fb:
            L.append("| %s | %s | %s | %s | %s | %s | %s | %sx | %sx | %s | %sx / %sx | %s / %s | %s | %s / %s |" % (
                r["model"], r["vertices"], r["representation"] + (
                    " (%s frames refused)" % r["frames_refused"] if r.get("frames_refused", "0") != "0" else ""),
                g(fl(r["s_median"])), g(fl(r["fair_ms"])), g(fl(r["fair_reuse_ms"])), g(fl(r["whole_step_ms"])),
                g(fl(r["speedup_whole_fair"]), 4), g(fl(r["speedup_whole_fair_reuse"]), 4), g(fl(r["cma_frame_ms"])),
                g(fl(r["speedup_fair"]), 4), g(fl(r["speedup_fair_reuse"]), 4), g(fl(r["max_err_u"]), 2),
                g(fl(r["max_err_force"]), 2), g(fl(r["naive_ms"])), g(fl(r["fair_vs_naive_u"]), 2),
                g(fl(r["fair_vs_naive_force"]), 2)))
        L += ["", "Fair FEM: the support's K_ff factored once (CHOLMOD), each frame's contact through the Schur "
              "complement of its 3s DOFs; + column reuse: solved columns kept, keyed by DOF. CMA whole step: the "
              "user's step, Simulation::step (Bullet queries, every active-set pass with its capacitance updates, "
              "the force) + the full-surface deformation; the FEM is charged one solve of the final active set only. "
              "CMA same BVP: capacitance set-up of the frame's S (updated from the last frame's) + solve + "
              "full-surface deformation, the FEM's problem exactly. The "
              "naive re-solve (fresh factorisation per frame) only checks the fair solutions; no ratio is quoted "
              "against it. Errors are against the fair FEM over every frame."]
        part = [r for r in fb if r.get("naive_frames") and r["naive_frames"] != r["frames_in_contact"]]
        for r in part[:1]:
            L += ["", "The naive re-solve ran on %s of the %s frames in contact of %s (%s vertices, GF columns for "
                  "the %s vertices the sequence can reach, on the FEM's own TetGen mesh of %s nodes)." % (
                      r["naive_frames"], r["frames_in_contact"], r["model"], r["vertices"], r["column_vertices"],
                      r["tet_nodes"])]
        L += ["", "Wavelet rows solve the dense row's active set and prescribed displacements of each frame with "
              "the fast-summation CMA (capacitance set-up by selective reconstruction, solve, fast summation)."]
    else:
        L.append("not run")

    # -- haptic latency
    hs = read_csv(raw, "haptic_step")
    L += ["", "## The whole haptic step when contact changes (graphics loop on the other core)", ""]
    if hs:
        L += ["| model | n | s | inverse cache | steps | p50 [us] | p99 [us] | p99.9 [us] | max [us] | "
              "query / update / solve p50 [us] |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in hs:
            if r["change"] != "both":
                continue
            L.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s / %s |" % (
                r["model"], r["vertices"], r["s"], r["cache"], r["steps"], g(fl(r["p50_us"])), g(fl(r["p99_us"])),
                g(fl(r["p999_us"])), g(fl(r["max_us"])), g(fl(r["query_p50_us"])), g(fl(r["update_p50_us"])),
                g(fl(r["solve_p50_us"]))))
        L += ["", "One step: Bullet query of the tool (broadphase + gaps), the capacitance update of a one-vertex "
              "change (adds and deletes alternating), solve and force. Add and delete rows separately in "
              "[bench_haptic_latency](benchmarks/bench_haptic_latency.md)."]
    else:
        L.append("not run")
    hl = read_csv(raw, "haptic_latency")
    L += ["", "## Haptic buffer evaluation only, no contact change (collision check + buffer force), with the "
          "graphics loop on the other core", ""]
    if hl:
        L += ["| model | n | GFs | s | steps | graphics frames | p50 [us] | p99 [us] | max [us] | "
              "p99 vs graphics idle |", "|---|---|---|---|---|---|---|---|---|---|"]
        alone = {(r["model"], r["representation"], r["s"]): fl(r["p99_us"]) for r in hl if r["graphics"] == "alone"}
        for r in hl:
            if r["graphics"] != "concurrent":
                continue
            a = alone.get((r["model"], r["representation"], r["s"]))
            L.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                r["model"], r["vertices"], r["representation"], r["s"], r["steps"], r["graphics_frames"],
                g(fl(r["p50_us"])), g(fl(r["p99_us"])), g(fl(r["max_us"])),
                g(fl(r["p99_us"]) / a, 3) + "x" if a else "n/a"))
        L += ["", "A 1 kHz loop has 1000 us per step; the max includes preemption by the OS on the shared machine."]
    else:
        L.append("not run")

    # -- run time against error
    L += ["", "## Run time against error: wavelet GFs and hierarchical constraint levels", ""]
    L += (TIME_VS_ERROR + ["", "Plot: [time_vs_error.png](benchmarks/time_vs_error.png)."]) if TIME_VS_ERROR \
        else ["not run"]

    # -- stability
    L += ["", "## Numerical stability", ""]
    walk = read_csv(raw, "stability_walk")
    if walk:
        L += ["| GF storage | contact-set changes | max drift residual | max rel. diff. vs fresh inverse | "
              "max rel. error vs direct FEM (force, u) |", "|---|---|---|---|---|"]
        for path in ("float64", "float32"):
            rows = [r for r in walk if r["path"] == path]
            if rows:
                L.append("| %s | %s | %s | %s | %s, %s |" % (
                    path, rows[-1]["step"], g(max(fl(r["max_residual"]) for r in rows), 2),
                    g(max(fl(r["err_vs_fresh"]) for r in rows), 2),
                    g(max(fl(r["err_force_vs_direct"]) for r in rows), 2),
                    g(max(fl(r["err_u_vs_direct"]) for r in rows), 2)))
        L += ["", "Bounds (the bench fails above them): drift and difference from a fresh inverse < 1e-9 on both "
              "storages (the capacitance algebra is double); error against a direct float64 FEM solve < 1e-8 "
              "with float64 GFs and < 1e-5 with float32 GF storage."]
    hap = read_csv(raw, "stability_haptic")
    if hap:
        h = hap[0]
        L += ["", "%s haptic steps with %s contact re-solves: %s non-finite forces (%s steps in contact, max |f| "
              "%s N)." % (h["steps"], h["solves"], h["nonfinite"], h["in_contact"], g(fl(h["max_force_n"])))]
    rss = read_csv(raw, "stability_rss")
    if rss:
        for run in sorted({r["run"] for r in rss}):
            v = [fl(r["rss_mib"]) for r in rss if r["run"] == run]
            half = v[len(v) // 2:]
            L.append("RSS over `%s` (%d samples): between %s and %s MiB; range over the second half of the "
                     "run %s MiB, last sample %s MiB (plot: benchmarks/stability_rss.png)." % (
                         run, len(v), g(min(v)), g(max(v)), g(max(half) - min(half), 2), g(v[-1])))
    cases = read_csv(raw, "stability_cases")
    if cases:
        L += ["", "Ill-conditioned cases against a direct solve (s = 10 top vertices pressed 1% of the size):", "",
              "| case | GF storage | rcond(C) | force rel. error | displacement rel. error |", "|---|---|---|---|---|"]
        for r in cases:
            L.append("| %s | %s | %s | %s | %s |" % (r["case"], r["storage"], g(fl(r["rcond"]), 2),
                                                 g(fl(r["err_force"]), 2), g(fl(r["err_u"]), 2)))
    sing = read_csv(raw, "stability_singular")
    if sing:
        acc = [r for r in sing if r["accepted"] == "1"]
        ref = [r for r in sing if r["accepted"] == "0"]
        L += ["", "Near-singular capacitance (vertex b's GF row/column a copy of vertex a's plus delta): the "
              "diagnostic `capacitance_rcond()` falls with delta (%s at delta = %s, %s at delta = %s); "
              "%d of %d sets were refused with `SingularCapacitanceError`, e.g. \"%s\", and the solver kept "
              "its last good constraint set and inverse (checked by the bench)." % (
                  g(fl(acc[0]["rcond"]), 2) if acc else "n/a", acc[0]["delta"] if acc else "n/a",
                  g(fl(acc[-1]["rcond"]), 2) if acc else "n/a", acc[-1]["delta"] if acc else "n/a",
                  len(ref), len(sing), ref[0]["message"].strip('"') if ref else "")]
    comp = read_csv(raw, "stability_compressed")
    if comp:
        L += ["", "Compressed (wavelet) GFs at high eps: a walk of contact patches of 1 to 150 vertices through "
              "the fast-summation CMA's sequential updating (stability of thresholded GFs at high eps):", "",
              "| wavelet | eps | compression | refused | non-finite | max rel. diff. vs fresh inverse | "
              "max force rel. error vs uncompressed CMA |", "|---|---|---|---|---|---|---|"]
        for r in comp:
            L.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                r["wavelet"], r["eps"], g(fl(r["compression"])), r["refused"], r["nonfinite"],
                g(fl(r["err_vs_fresh"]), 2), g(fl(r["err_force"]), 2)))

    # -- skip
    sk = read_csv(raw, "skip")
    L += ["", "## Skipping what the scene does not need", ""]
    if sk:
        L += ["| variant (%s, %s vertices) | time per frame [ms] | ratio |" % (sk[0]["model"], sk[0]["vertices"]),
              "|---|---|---|"]
        for r in sk:
            L.append("| %s | %s | %s |" % (r["variant"].strip('"'), g(fl(r["median_ms"])), g(fl(r["ratio"]))))
    else:
        L.append("not run")

    # -- scaling
    L += ["", "## Scaling", ""]
    if SLOPES:
        L += ["Log-log slopes from [bench_scaling](benchmarks/bench_scaling.md) (plots there):", ""] + SLOPES
        L += ["", "At these small sizes fixed costs (process start, TetGen, BLAS call overhead) flatten the "
              "slopes; the largest-3 column is nearer the asymptotic growth."]
    else:
        L.append("not run")

    # -- thesis
    L += ["", "## Against the thesis (Tables 7.1-7.7)", "",
          "The thesis's times are from unoptimised Java on a 450 MHz Pentium III; the ratio is thesis / ours."]
    cu = logs.get("bench_capacitance_updating", "")
    h, rows = find_table(cu, "fresh inversion of C")
    if rows:
        L += ["", "Table 7.1 (capacitance LU / inversion and solve; GF summation for n = 100 in the thesis, "
              "n = 642 here):", "", "| s | thesis LU factor [ms] | ours: inversion [ms] | ratio | thesis solve [ms] | "
              "ours [ms] | ratio | thesis summation [ms] | ours [ms] (n = 642) | ratio |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            s = int(first_number(r[0]))
            if s not in THESIS_71:
                continue
            ours = [first_number(r[i]) / 1e3 for i in (1, 2, 3)]
            t = THESIS_71[s]
            L.append("| %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                s, g(t[0]), g(ours[0]), g(t[0] / ours[0]), g(t[1]), g(ours[1]), g(t[1] / ours[1]),
                g(t[2]), g(ours[2]), g(t[2] / ours[2])))
    else:
        L += ["", "Table 7.1: bench_capacitance_updating not run in this mode."]
    h, rows = find_table(cu, "s+ or s-")
    if rows:
        L += ["", "Tables 7.2-7.4 (one node added to or deleted from an inverse of size s2):", "",
              "| s2 | thesis add [ms] | ours [ms] | ratio | thesis delete [ms] | ours [ms] | ratio |",
              "|---|---|---|---|---|---|---|"]
        ia, idl = col(h, "add"), col(h, "delete")
        for r in rows:
            s2, k = first_number(r[0]), first_number(r[1])
            if k != 1 or int(s2) not in THESIS_ADD1:
                continue
            a, d = first_number(r[ia]) / 1e3, first_number(r[idl]) / 1e3
            ta, td = THESIS_ADD1[int(s2)], THESIS_DEL1[int(s2)]
            L.append("| %d | %s | %s | %s | %s | %s | %s |" % (s2, g(ta), g(a), g(ta / a), g(td), g(d), g(td / d)))
    pm = logs.get("bench_precompute_methods", "")
    h, rows = find_table(pm, "BEM time")
    summ = read_csv(raw, "scaling_summation")
    # bench_precompute_cma's full deformation for s = 1, by the vertex count of its precompute table
    pc = logs.get("bench_precompute_cma", "")
    hv, vrows = find_table(pc, "tet nodes / tets")
    hc, crows = find_table(pc, "full deformation")
    cma_sim = {}
    if vrows and crows:
        nv = {r[0]: int(first_number(r[col(hv, "vertices")])) for r in vrows}
        for r in crows:
            if r[0] in nv and first_number(r[1]) == 1:
                cma_sim.setdefault(nv[r[0]], []).append(first_number(r[col(hc, "full deformation")]) / 1e3)
    if rows:
        iv, ib, ifm, imc = col(h, "vertices"), col(h, "BEM time"), col(h, "FEM time"), col(h, "FEM columns")
        L += ["", "Table 7.7 (BEM precompute of every free vertex's GFs; \"Sim\": the point-contact deformation "
              "response, here the full deformation sum for s = 1 from bench_scaling, else bench_precompute_cma):", "",
              "| thesis model | n | thesis precompute | ours: BEM [s] | ratio | ours: FEM [s] (column method) | thesis Sim [ms] | "
              "ours [ms] | ratio |", "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            n = int(first_number(r[iv]))
            if n not in THESIS_77:
                continue
            tp, tsim, name = THESIS_77[n]
            bem, fem = first_number(r[ib]), first_number(r[ifm])
            sim = [fl(x["median_us"]) / 1e3 for x in summ if int(x["n"]) == n and x["s"] == "1"] + cma_sim.get(n, [])
            how = " (%s)" % r[imc].strip() if imc is not None else ""
            L.append("| %s | %d | %s s | %s | %s | %s%s | %s | %s | %s |" % (
                name, n, g(tp), g(bem), g(tp / bem), g(fem), how, g(tsim), g(sim[0]) if sim else "n/a",
                g(tsim / sim[0]) if sim else "n/a"))
    else:
        L += ["", "Table 7.7: bench_precompute_methods not run in this mode."]
    L += ["", "Tables 7.5 and 7.6 (wavelet compression, selective reconstruction): see "
          "[bench_wavelet_compression](benchmarks/bench_wavelet_compression.md) and "
          "[multiresolution.md](multiresolution.md); hierarchical levels: "
          "[bench_hierarchical_levels](benchmarks/bench_hierarchical_levels.md)."]
    return "\n".join(L) + "\n"


SLOPES = []


def rerun_note(raw):
    """The benches that `run_benchmarks.sh --only` reran into this run's outputs, if any."""
    path = os.path.join(raw, "rerun.txt")
    if not os.path.exists(path):
        return ""
    names = sorted(set(open(path).read().split()))
    return " (and of later `--only` reruns of %s)" % ", ".join(names)


def results_large(raw, out, runs):
    """--large: the bunny wavelet benches (their CSVs merged and plotted by plot_wavelet_bench.py) and the 10k FEM columns."""
    L = ["# Large benchmarks: wavelet GFs of 5k-10k-vertex models, and every FEM column of one", "",
         "Written by `scripts/bench_report.py` from the outputs of one run of%s" % rerun_note(raw), "", "```bash",
         "bash scripts/run_benchmarks.sh --large", "```", "",
         "(models made by `scripts/make_bench_models.sh`: dense BEM point GFs of the remeshed bunny, and "
         "hierarchical GFs computed directly by FEM; tables per bench below, plots from all their rows).", "", "| bench | command | status | wall time [s] |", "|---|---|---|---|"]
    for r in runs:
        L.append("| [%s](%s.md) | `%s %s` | %s | %s |" % (
            r["bench"], r["bench"], r.get("binary") or r["bench"].split("_bunny")[0], r["arguments"].strip('"'),
            "ok" if r["status"] == "0" else "FAILED (%s)" % r["status"], r["seconds"]))
    rows, header = [], None
    for f in sorted(os.listdir(raw)):
        # the merged file of an earlier report is not an input
        if f.startswith("wavelet_compression") and f.endswith(".csv") and f != "wavelet_compression_all.csv":
            with open(os.path.join(raw, f)) as h:
                lines = h.read().splitlines()
            if lines:
                header = lines[0]
                rows += lines[1:]
    if header:
        merged = os.path.join(raw, "wavelet_compression_all.csv")
        with open(merged, "w") as h:
            h.write("\n".join([header] + rows) + "\n")
        subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "plot_wavelet_bench.py"), merged, out],
                       check=True)
        for p in ("wavelet_error_vs_compression.png", "wavelet_time_vs_error.png", "wavelet_time_vs_nnz.png"):
            L += ["", "![%s](%s)" % (p, p)]
    return "\n".join(L) + "\n"


def summary(raw, out, runs, command, date, mode):
    """Merges the benches' summary_<bench>.json (flat: key -> number or null, key + "_note" ->
    string) into OUT/summary.json with the command and date; a bench that failed in this
    run contributes nothing (listed under "failed"). A malformed file or a key written by
    two benches stops the report, naming them."""
    import json
    status = {r["bench"]: r["status"] for r in runs}
    merged, source, failed = {}, {}, []
    for f in sorted(os.listdir(raw)):
        if not (f.startswith("summary_") and f.endswith(".json")):
            continue
        bench = f[len("summary_"):-len(".json")]
        if status.get(bench, "0") != "0":
            failed.append(bench)
            continue
        path = os.path.join(raw, f)
        try:
            with open(path) as h:
                d = json.load(h)
        except ValueError as e:
            sys.exit("bench_report: %s is not JSON: %s" % (path, e))
        if not isinstance(d, dict):
            sys.exit("bench_report: %s is not a JSON object" % path)
        for k, v in d.items():
            ok = isinstance(v, str) if k.endswith("_note") else (v is None or (isinstance(v, (int, float))
                                                                                and not isinstance(v, bool)))
            if not ok:
                sys.exit("bench_report: %s: key '%s' has a %s value (numbers, null, or a string for a *_note key)"
                         % (path, k, type(v).__name__))
            if isinstance(v, float) and not math.isfinite(v):
                v = None  # json reads NaN and Infinity, which are not JSON
            if k in merged:
                sys.exit("bench_report: key '%s' written by both %s and %s" % (k, source[k], bench))
            merged[k], source[k] = v, bench
    doc = {"command": command, "date": date, "mode": mode}
    rerun = rerun_note(raw)
    if rerun:
        doc["reruns"] = rerun.strip(" ()")
    if failed:
        doc["failed"] = failed
    doc.update(merged)
    doc["sources"] = {k: source[k] for k in merged if not k.endswith("_note")}
    with open(os.path.join(out, "summary.json"), "w") as h:
        json.dump(doc, h, indent=2, sort_keys=False)
        h.write("\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--results", required=True)
    ap.add_argument("--mode", default="full")
    ap.add_argument("--command", default="scripts/run_benchmarks.sh")
    ap.add_argument("--date", default="")
    a = ap.parse_args()
    runs = read_csv(a.raw, "runs")
    logs = {}
    for r in runs:
        name = r["bench"]
        log = os.path.join(a.raw, name + ".log")
        text = open(log).read() if os.path.exists(log) else ""
        logs[name] = text
        pngs, extra = [], ""
        if name in PLOTTERS and r["status"] == "0":
            pngs, extra = PLOTTERS[name](a.raw, a.out)
        if name == "bench_scaling":
            SLOPES.extend(line for line in extra.splitlines() if line.startswith("|"))
        with open(os.path.join(a.out, name + ".md"), "w") as f:
            f.write("# %s\n\n" % name)
            f.write("`%s %s` — %s, %s s (written by scripts/run_benchmarks.sh)\n\n" % (
                name, r["arguments"].strip('"'), "ok" if r["status"] == "0" else "FAILED, exit " + r["status"],
                r["seconds"]))
            f.write(text.replace("\n\n", "\n\n") + "\n")
            f.write(extra)
            for p in pngs:
                f.write("\n![%s](%s)\n" % (p, p))
            if r["status"] != "0":
                err = os.path.join(a.raw, name + ".err")
                if os.path.exists(err):
                    f.write("\n```\n%s\n```\n" % open(err).read()[-3000:])
    summary(a.raw, a.out, runs, a.command, a.date, a.mode)
    with open(a.results, "w") as f:
        f.write(results_large(a.raw, a.out, runs) if a.mode == "large" else results(a.raw, runs, logs, a.mode))


if __name__ == "__main__":
    main()
