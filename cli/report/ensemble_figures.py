#!/usr/bin/python3
"""Figures of an ensemble of fillings (`janssen ensemble`, docs/ensemble.md), from its CSV files.

usage: ensemble_figures.py DIR

Reads DIR/profiles_S.csv, functions_S.csv, profiles_windows.csv, functions_windows.csv,
realizations.csv and pooled.csv; writes DIR/fig_ensemble_S.png, fig_ensemble_KS.png,
fig_ensemble_K.png and fig_ensemble_estimates.png. Without matplotlib it writes the reason to
DIR/figures_note.txt and exits 0 (the ensemble report then says why it has no figures).
Run with Debian's /usr/bin/python3 (numpy and matplotlib from python3-numpy/python3-matplotlib).
"""
import csv
import math
import os
import sys


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for row in rows:
        for k, v in row.items():
            try:
                out.setdefault(k, []).append(float(v))
            except ValueError:
                out.setdefault(k, []).append(v)
    return out


def by_realization(table, ycol):
    curves = {}
    for r, x, y in zip(table.get("realization", []), table.get("x", []), table.get(ycol, [])):
        curves.setdefault(int(r), ([], []))
        curves[int(r)][0].append(x)
        curves[int(r)][1].append(y)
    return curves


def band(ax, x, mean, sd, color, label, style="-"):
    lo = [m - s if math.isfinite(s) else math.nan for m, s in zip(mean, sd)]
    hi = [m + s if math.isfinite(s) else math.nan for m, s in zip(mean, sd)]
    ax.plot(mean, x, style, color=color, lw=2, label=label + " mean")
    ax.plot(lo, x, ":", color=color, lw=1.2, label=label + " mean ± sd")
    ax.plot(hi, x, ":", color=color, lw=1.2)


def profile_figure(plt, d, out_name, per_real, per_col, funcs, mean_col, sd_col, model_mean, model_sd, xlabel, title):
    fig, ax = plt.subplots(figsize=(5.2, 6))
    for i, (x, y) in sorted(per_real.items()):
        ax.plot(y, x, color="0.75", lw=0.8, label="realizations" if i == min(per_real) else None)
    band(ax, funcs["x"], funcs[mean_col], funcs[sd_col], "C0", "ensemble")
    if any(math.isfinite(v) for v in funcs[model_mean]):
        band(ax, funcs["x"], funcs[model_mean], funcs[model_sd], "C3", "model", style="--")
    ax.invert_yaxis()
    ax.set_ylabel("depth x / R")
    ax.set_xlabel(xlabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(d, out_name), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as e:  # noqa: BLE001 - any import failure means no figures
        with open(os.path.join(d, "figures_note.txt"), "w") as f:
            f.write(f"Figures were not drawn: matplotlib could not be imported ({e}); install python3-matplotlib.\n")
        print(f"ensemble_figures.py: no figures: matplotlib could not be imported ({e})")
        return 0

    fs = read_csv(os.path.join(d, "functions_S.csv"))
    ps = by_realization(read_csv(os.path.join(d, "profiles_S.csv")), "S")
    profile_figure(plt, d, "fig_ensemble_S.png", ps, "S", fs, "mean", "sd", "model_mean", "model_sd",
                   "S(x) / (R gamma)", "vertical stress S(x): realizations, ensemble and model")
    fw = read_csv(os.path.join(d, "functions_windows.csv"))
    if fw.get("x"):
        pw = read_csv(os.path.join(d, "profiles_windows.csv"))
        profile_figure(plt, d, "fig_ensemble_KS.png", by_realization(pw, "KS"), "KS", fw, "KS_mean", "KS_sd",
                       "KS_model_mean", "KS_model_sd", "K S (window mean) / (R gamma)", "normal wall stress K S")
        profile_figure(plt, d, "fig_ensemble_K.png", by_realization(pw, "K"), "K", fw, "K_mean", "K_sd",
                       "K_model_mean", "K_model_sd", "K (window mean)", "side pressure factor K")

    reals = read_csv(os.path.join(d, "realizations.csv"))
    pooled = read_csv(os.path.join(d, "pooled.csv"))
    names = pooled.get("parameter", [])
    fig, axes = plt.subplots(1, len(names), figsize=(2.4 * len(names), 3.4))
    for ax, name, mean, se in zip(axes, names, pooled["mean"], pooled["se"]):
        idx = reals["realization"]
        vals, errs = reals[name], reals[name + "_se"]
        ax.errorbar(idx, vals, yerr=[e if math.isfinite(e) else 0 for e in errs], fmt="o", ms=3, lw=0.8, color="C0")
        if math.isfinite(mean):
            ax.axhline(mean, color="C3", lw=1.2)
            if math.isfinite(se):
                ax.axhspan(mean - se, mean + se, color="C3", alpha=0.2)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("realization", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle("per-realization estimates ± SE; pooled mean ± SE (red)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig_ensemble_estimates.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
