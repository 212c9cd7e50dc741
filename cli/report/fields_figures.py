#!/usr/bin/python3
"""Figures and tables of docs/fields.md from `janssen measure --stress-field --csv-dir` folders.
Usage: fields_figures.py OUT_DIR --silo LABEL=DIR [--silo ...] [--heap LABEL=DIR1,DIR2,...] [--bin 0.2]
Silo folders need stress_field.csv and stress_field_stats.json; heap folders floor.csv and heap.json.
Writes OUT_DIR/fields_*.png and prints markdown tables (stdout)."""
import argparse
import csv
import json
import math
import os
import sys


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def gamma_pdf(x, k, lam):
    return math.exp(k * math.log(lam) + (k - 1) * math.log(x) - lam * x - math.lgamma(k)) if x > 0 else 0.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--silo", action="append", default=[])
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
