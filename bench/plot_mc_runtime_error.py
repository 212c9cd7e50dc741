#!/usr/bin/python3
"""Plot error against run time from mc_runtime_error_benchmark's CSV (Debian's python3-matplotlib).

Usage: /usr/bin/python3 bench/plot_mc_runtime_error.py [bench/mc_runtime_error.csv] [docs/mc_runtime_error.png]
One panel per quantity (E S(10), Var S(10), Var M_0.5(5)); per solver (series-cv: control variate,
series-rg: randomized truncation) a line of the mean standard
error and markers of the RMSE measured over the replications, against the process CPU time of a
run (both threads summed; wall time on an idle 2-core machine is about half of it). A fourth panel
shows the multilevel cost against its target RMSE with the fitted slope (theory: -2).
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def slope(xs, ys):
    lx = [math.log(v) for v in xs]
    ly = [math.log(v) for v in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "bench/mc_runtime_error.csv"
    dst = sys.argv[2] if len(sys.argv) > 2 else "docs/mc_runtime_error.png"
    rows = [r for r in csv.DictReader(open(src)) if r["solver"] in ("series", "series-cv", "series-rg", "grid", "mlmc", "cvode")]
    quantities = ["E S(10)", "Var S(10)", "Var M_0.5(5)"]
    colors = {"series": "C0", "series-cv": "C4", "series-rg": "C5", "grid": "C1", "mlmc": "C2", "cvode": "C3"}
    fig, axes = plt.subplots(1, 4, figsize=(19, 4.6))
    for ax, q in zip(axes, quantities):
        for solver, color in colors.items():
            pts = sorted((float(r["cpu_s"]), float(r["se"]), float(r["rmse"])) for r in rows
                         if r["solver"] == solver and r["quantity"] == q)
            if not pts:
                continue
            t, se, rmse = zip(*pts)
            ax.loglog(t, se, "-", color=color, label=f"{solver}: mean SE")
            ax.loglog(t, rmse, "o", color=color, mfc="none", label=f"{solver}: measured RMSE")
        ax.set_title(f"{q}, paper point e = 1.21")
        ax.set_xlabel("CPU time per run [s] (2 threads summed)")
        ax.set_ylabel("error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    ax = axes[3]
    ml = sorted({(float(r["setting"].split()[1]), float(r["cpu_s"])) for r in rows if r["solver"] == "mlmc"})
    if len(ml) >= 2:
        eps, cpu = zip(*ml)
        tail = f", 3 smallest eps: {slope(eps[:3], cpu[:3]):.2f}" if len(ml) > 3 else ""
        ax.loglog(eps, cpu, "^-", color="C2", label=f"mlmc: cost ~ eps^{slope(eps, cpu):.2f}{tail}")
        ref = [cpu[-1] * (e / eps[-1]) ** -2 for e in eps]
        ax.loglog(eps, ref, "k--", label="eps^-2")
        ax.set_xlabel("target RMSE eps on Var S(10)")
        ax.set_ylabel("CPU time per run [s]")
        ax.set_title("multilevel cost against target")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=100)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
