#!/usr/bin/env python3
"""Plot RMSE against wall time from mc_runtime_error_benchmark's CSV (python3-matplotlib).

Usage: plot_mc_runtime_error.py [bench/mc_runtime_error.csv] [docs/mc_runtime_error.png]
One panel per quantity (E S(10), Var S(10), Var M_0.5(5)); one line per solver; the
multilevel line is annotated with its fitted slope of log(time) against log(RMSE).
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "bench/mc_runtime_error.csv"
    dst = sys.argv[2] if len(sys.argv) > 2 else "docs/mc_runtime_error.png"
    rows = [r for r in csv.DictReader(open(src)) if r["solver"] in ("series", "grid", "mlmc", "cvode")]
    quantities = ["E S(10)", "Var S(10)", "Var M_0.5(5)"]
    styles = {"series": "o-", "grid": "s-", "mlmc": "^-", "cvode": "d-"}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for ax, q in zip(axes, quantities):
        for solver, style in styles.items():
            pts = sorted((float(r["wall_s"]), float(r["rmse"])) for r in rows
                         if r["solver"] == solver and r["quantity"] == q)
            if not pts:
                continue
            t, e = zip(*pts)
            label = solver
            if solver == "mlmc" and len(pts) >= 2:
                # least-squares slope of log t against log RMSE (theory: -2)
                lx = [math.log(v) for v in e]
                ly = [math.log(v) for v in t]
                mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
                slope = sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
                label = f"mlmc (time ~ RMSE^{slope:.2f})"
            ax.loglog(t, e, style, label=label)
        ax.set_title(f"{q}, paper point e = 1.21")
        ax.set_xlabel("wall time per run [s] (2 threads)")
        ax.set_ylabel("RMSE over replications")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
