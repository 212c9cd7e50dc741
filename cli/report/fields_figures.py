#!/usr/bin/python3
"""Figures and tables of docs/fields.md from `janssen measure --stress-field --csv-dir` folders.
Usage: fields_figures.py OUT_DIR --silo LABEL=DIR [--silo ...] [--ensemble LABEL=ENSEMBLE_DIR ...]
                         [--heap LABEL=DIR1,DIR2,...] [--bin 0.2]
Silo folders need stress_field.csv and stress_field_stats.json; --ensemble pools the K-field statistics of
the fillings ENSEMBLE_DIR/realizations/r*/stress_field_stats.json (an ensemble or a study level; mean +- se over
fillings); heap folders floor.csv and heap.json.
Writes OUT_DIR/fields_*.png and prints markdown tables (stdout)."""
import argparse
import csv
import glob
import json
import math
import os
import sys


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def gamma_pdf(x, k, lam):
    return math.exp(k * math.log(lam) + (k - 1) * math.log(x) - lam * x - math.lgamma(k)) if x > 0 else 0.0


def mean_se(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), 0
    m = sum(v) / n
    se = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1) / n) if n > 1 else float("nan")
    return m, se, n


def fisher_combined_p(ps):
    """Fisher's method: X = -2 sum ln p_i ~ chi^2(2n) for n independent tests;
    P(chi^2(2n) > X) = exp(-X/2) sum_{k<n} (X/2)^k / k!."""
    ps = [max(p, 1e-300) for p in ps]
    half = -sum(math.log(p) for p in ps)
    term, total = 1.0, 1.0
    for k in range(1, len(ps)):
        term *= half / k
        total += term
    return min(1.0, math.exp(-half) * total)


def pool_ensembles(specs, out, plt):
    """K-field statistics pooled over fillings: mean +- se (sd / sqrt(n)) of each filling's value."""
    rows = [
        ("K mean (interior)", lambda s: s["K_mean"]),
        ("K sd", lambda s: s["K_sd"]),
        ("gamma shape k (all nodes)", lambda s: s["gamma_fit_all_nodes"]["shape"]),
        ("intensity I = 2 Var K L_int (R)", lambda s: s["intensity_all"]),
        ("correlation length, depth (integral, d)", lambda s: s["correlation_length_depth"]["integral_d"]),
        ("correlation length, width (integral, d)", lambda s: s["correlation_length_width"]["integral_d"]),
        ("K, centre column", lambda s: s["columns"][0]["mean"]),
        ("intensity, centre column (R)", lambda s: s["columns"][0]["intensity"]),
        ("K, wall column (field)", lambda s: s["wall"]["K_field_mean"]),
        ("intensity, wall column (R)", lambda s: s["columns"][-1]["intensity"]),
        ("K at the wall, traction / S (the paper's K)", lambda s: s["wall"]["K_wall_mean"]),
    ]
    groups = []
    for spec in specs:
        label, root = spec.split("=", 1)
        paths = sorted(glob.glob(os.path.join(glob.escape(root), "realizations", "r*", "stress_field_stats.json")))
        stats = [json.load(open(p)) for p in paths]
        if stats:
            groups.append((label, stats))
    if not groups:
        return
    print()
    print("| quantity | " + " | ".join(f"{lab} (n = {len(st)})" for lab, st in groups) + " |")
    print("|---|" + "---|" * len(groups))
    for name, get in rows:
        cells = []
        for _, stats in groups:
            m, se, _ = mean_se([get(s) for s in stats])
            cells.append(f"{m:.3f} +- {se:.3f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    cells = []
    for _, stats in groups:
        gofs = [s["goodness_of_fit_thinned"] for s in stats]
        tested = [g for g in gofs if "ks_p_value" in g]
        rej = sum(1 for g in tested if g["ks_p_value"] < 0.05 or g["ad_p_value"] < 0.05)
        best = {}
        for g in tested:
            best[g.get("best_by_aic", "-")] = best.get(g.get("best_by_aic", "-"), 0) + 1
        thin = sum(g["n"] for g in gofs) / len(gofs)
        fisher = (f"; Fisher combined p: KS {fisher_combined_p([g['ks_p_value'] for g in tested]):.3g}, "
                  f"AD {fisher_combined_p([g['ad_p_value'] for g in tested]):.3g}") if tested else ""
        cells.append(f"gamma rejected (KS or AD p < 0.05) in {rej} of {len(tested)}; best by AIC "
                     + ", ".join(f"{k} {v}" for k, v in sorted(best.items())) + f"; thinned n {thin:.0f} on average"
                     + fisher)
    print("| goodness of fit of the gamma law (thinned nodes) | " + " | ".join(cells) + " |")

    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    for i, (label, stats) in enumerate(groups):
        c = f"C{i}"
        ncol = min(len(s["columns"]) for s in stats)
        X = [stats[0]["columns"][j]["abs_X"] for j in range(ncol)]
        for key, style, name in (("mean", "-", "mean"), ("intensity", "--", "intensity")):
            ms = [mean_se([s["columns"][j][key] for s in stats]) for j in range(ncol)]
            axs[0].errorbar(X, [m for m, _, _ in ms], yerr=[se if math.isfinite(se) else 0.0 for _, se, _ in ms], fmt=style, color=c, capsize=2,
                            label=f"{label} {name}")
        for key, style, name in (("correlation_depth", "-", "depth"), ("correlation_width", "--", "width")):
            nl = min(len(s[key]) for s in stats)
            ms = [mean_se([s[key][j]["rho"] for s in stats]) for j in range(nl)]
            axs[1].errorbar([stats[0][key][j]["lag"] for j in range(nl)], [m for m, _, _ in ms],
                            yerr=[se if math.isfinite(se) else 0.0 for _, se, _ in ms], fmt=style, color=c, capsize=1, label=f"{label} {name}")
    axs[0].set_xlabel("|X| (0 centre, 1 wall)")
    axs[0].set_title("K by column: mean, intensity (mean +- se over fillings)")
    axs[1].axhline(0, color="k", lw=0.5)
    axs[1].set_xlabel("lag / R")
    axs[1].set_title("correlation of K - column mean (mean +- se)")
    for ax in axs:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fields_K_ensemble.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--silo", action="append", default=[])
    ap.add_argument("--ensemble", action="append", default=[])
    ap.add_argument("--heap", action="append", default=[])
    ap.add_argument("--bin", type=float, default=0.2)
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    silos = []
    for spec in a.silo:
        label, d = spec.rsplit("=", 1)
        st = json.load(open(os.path.join(d, "stress_field_stats.json")))
        rows = read_csv(os.path.join(d, "stress_field.csv"))
        lo, hi = st["interior"]["depth_min"], st["interior"]["depth_max"]
        K = [float(r["K"]) for r in rows if lo - 1e-9 <= float(r["x"]) <= hi + 1e-9]
        silos.append((label, st, K))
    if silos:
        print("| filling | nodes | K mean | K sd | gamma shape k | thinned n | KS p | AD p | best by AIC | corr. length depth (d) | corr. length width (d) | intensity I (R) | K wall column | K wall (traction / S) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for label, st, K in silos:
            g, t = st["gamma_fit_all_nodes"], st["goodness_of_fit_thinned"]
            print(f"| {label} | {st['interior']['nodes']} | {st['K_mean']:.3f} | {st['K_sd']:.3f} | {g['shape']:.2f} | {t['n']} | "
                  f"{t.get('ks_p_value', float('nan')):.3f} | {t.get('ad_p_value', float('nan')):.3f} | {t.get('best_by_aic', '-')} | "
                  f"{st['correlation_length_depth']['integral_d']:.2f} | {st['correlation_length_width']['integral_d']:.2f} | "
                  f"{st['intensity_all']:.3f} | {st['wall']['K_field_mean']:.3f} | {st['wall']['K_wall_mean']:.3f} |")
        fig, axs = plt.subplots(1, 4, figsize=(16, 3.6))
        for i, (label, st, K) in enumerate(silos):
            c = f"C{i}"
            g = st["gamma_fit_all_nodes"]
            top = sorted(K)[int(0.995 * (len(K) - 1))]
            axs[0].hist(K, bins=60, range=(0, top), density=True, alpha=0.45, color=c, label=label)
            xs = [top * (j + 0.5) / 200 for j in range(200)]
            axs[0].plot(xs, [gamma_pdf(x, g["shape"], g["rate"]) for x in xs], color=c)
            axs[1].plot([p["lag"] for p in st["correlation_depth"]], [p["rho"] for p in st["correlation_depth"]], color=c, label=label + ", depth")
            axs[1].plot([p["lag"] for p in st["correlation_width"]], [p["rho"] for p in st["correlation_width"]], "--", color=c, label=label + ", width")
            cols = st["columns"]
            axs[2].plot([q["abs_X"] for q in cols], [q["mean"] for q in cols], color=c, label=label + " mean")
            axs[2].plot([q["abs_X"] for q in cols], [q["intensity"] for q in cols], "--", color=c, label=label + " intensity")
            w = st["wall"]["curve"]
            axs[3].plot([p["x"] for p in w], [0.5 * (p["K_field_left"] + p["K_field_right"]) for p in w], color=c, label=label + " wall column")
            axs[3].plot([p["x"] for p in w], [0.5 * (p["K_wall_left"] + p["K_wall_right"]) for p in w], ":", color=c, label=label + " wall traction / S")
        axs[0].set_xlabel("K = sxx / syy (interior nodes)")
        axs[0].set_title("one-point distribution, gamma MLE")
        axs[1].axhline(0, color="k", lw=0.5)
        axs[1].set_xlabel("lag / R")
        axs[1].set_title("correlation of K - column mean")
        axs[2].set_xlabel("|X| (0 centre, 1 wall)")
        axs[2].set_title("by column: mean, intensity")
        axs[3].set_xlabel("depth x / R")
        axs[3].set_title("K at the walls (mean of both sides)")
        for ax in axs:
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "fields_K.png"), dpi=110)
        plt.close(fig)

    if a.ensemble:
        pool_ensembles(a.ensemble, a.out, plt)

    if a.heap:
        print()
        print("| heap case | fillings | angle of repose [deg] | half base L [m] | height [m] | p(0) / p_mean | max p / p_mean at |X| | dip (p(0) below the max by more than 2 se) |")
        print("|---|---|---|---|---|---|---|---|")
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for i, spec in enumerate(a.heap):
            label, ds = spec.rsplit("=", 1)
            dirs = [d for d in ds.split(",") if os.path.exists(os.path.join(d, "heap.json"))]
            if not dirs:
                continue
            nb = int(round(1.2 / a.bin))
            centres = [(k + 0.5) * a.bin for k in range(nb)]  # bins of |X| / L (folded)
            profiles, meta = [], []
            for d in dirs:
                h = json.load(open(os.path.join(d, "heap.json")))
                L, pm = h["half_base_width_m"], h["mean_pressure_N_per_m"]
                p = [0.0] * nb
                for r in read_csv(os.path.join(d, "floor.csv")):
                    u = abs(float(r["X"])) / L
                    k = int(u / a.bin)
                    if k < nb:
                        p[k] += float(r["normal"]) / (2 * a.bin * L) / pm
                profiles.append(p)
                meta.append(h)
            n = len(profiles)
            mean = [sum(p[k] for p in profiles) / n for k in range(nb)]
            se = [math.sqrt(sum((p[k] - mean[k]) ** 2 for p in profiles) / (n - 1) / n) if n > 1 else 0.0 for k in range(nb)]
            c = f"C{i}"
            ax.errorbar(centres, mean, yerr=se, color=c, capsize=3, label=f"{label} ({n} fillings)")
            kmax = max(range(nb), key=lambda k: mean[k])
            dip = kmax > 0 and mean[kmax] - mean[0] > 2 * math.hypot(se[kmax], se[0])
            ang = [m["angle_of_repose_deg"] for m in meta]
            am = sum(ang) / n
            asd = math.sqrt(sum((v - am) ** 2 for v in ang) / (n - 1)) if n > 1 else 0.0
            print(f"| {label} | {n} | {am:.1f} +- {asd / math.sqrt(n):.1f} | {sum(m['half_base_width_m'] for m in meta) / n:.3f} | "
                  f"{sum(m['height_m'] for m in meta) / n:.3f} | {mean[0]:.2f} +- {se[0]:.2f} | {mean[kmax]:.2f} +- {se[kmax]:.2f} at {centres[kmax]:.2f} | {'yes' if dip else 'no'} |")
        ax.set_xlabel("|X| / L (L the half base width)")
        ax.set_ylabel("base pressure / mean pressure under the heap")
        ax.set_title(f"Heap base pressure, bins of {a.bin} L folded about the release point, mean +- se")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "fields_heap_pressure.png"), dpi=110)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
