#!/usr/bin/python3
"""Side-by-side markdown table of finished ensembles (`janssen ensemble`, docs/ensemble.md).

usage: ensemble_tables.py LABEL=DIR [LABEL=DIR ...] [--quantities kappa_K,I_K,...]

One column per ensemble (LABEL is split at the first "="), one row per quantity:
- the estimates (kappa_K, I_K, I_K_grain, mu_m, mu_I, alpha): the ensemble's pooled mean +- SE
  (DIR/ensemble.json "pooled": sd / sqrt(n) over the estimated realizations; "(n k)" when only k
  realizations have a finite estimate);
- the filling scalars of DIR/realizations.csv (wall_share, floor_share, packing_fraction,
  fill_height_over_R): mean +- SE over the realizations;
- psi6_local, psi6_global, six_coordinated, mean_neighbours from DIR/realizations/rNNNN/structure.json
  (`janssen structure FILLING --json ...`) where present: mean +- SE over the realizations that have one
  (rows left out when no ensemble has one);
- the first row says how many realizations were estimated out of those requested.
Run with Debian's /usr/bin/python3 (standard library only).
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys

ESTIMATES = ["kappa_K", "I_K", "I_K_grain", "mu_m", "mu_I", "alpha"]
SCALARS = ["wall_share", "floor_share", "packing_fraction", "fill_height_over_R"]
STRUCTURE = ["psi6_local", "psi6_global", "six_coordinated", "mean_neighbours"]
DEFAULT = ",".join(ESTIMATES + ["wall_share", "packing_fraction"] + STRUCTURE)


def fmt_pm(value, se):
    """value +- se, value to the se's second significant digit."""
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return "-"
    if not isinstance(se, (int, float)) or not math.isfinite(se) or se <= 0:
        return f"{value:.4g}"
    d = max(0, 1 - math.floor(math.log10(se)))
    return f"{value:.{d}f} ± {se:.{d}f}"


def mean_se(values):
    v = [x for x in values if isinstance(x, (int, float)) and math.isfinite(x)]
    if not v:
        return None
    m = statistics.fmean(v)
    se = statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
    return m, se, len(v)


def read_ensemble(path):
    with open(os.path.join(path, "ensemble.json")) as f:
        ens = json.load(f)
    rows = []
    csv_path = os.path.join(path, "realizations.csv")
    if os.path.exists(csv_path):
        with open(csv_path, newline="") as f:
            rows = list(csv.DictReader(f))
    structures = []
    for r in ens.get("realizations", []):
        s = os.path.join(path, "realizations", f"r{int(r['index']):04d}", "structure.json")
        if os.path.exists(s):
            with open(s) as f:
                structures.append(json.load(f))
    return ens, rows, structures


def cell(quantity, ens, rows, structures):
    if quantity in ESTIMATES:
        p = ens.get("pooled", {}).get(quantity)
        if not p:
            return "-"
        text = fmt_pm(p.get("mean"), p.get("se"))
        estimated = ens.get("realizations_estimated", p.get("n"))
        if p.get("n") is not None and estimated is not None and p["n"] < estimated:
            text += f" (n {p['n']})"
        return text
    if quantity in STRUCTURE:
        r = mean_se([s.get(quantity) for s in structures])
    else:
        r = mean_se([float(row[quantity]) for row in rows if row.get(quantity) not in (None, "")])
    if r is None:
        return "-"
    m, se, n = r
    text = fmt_pm(m, se)
    return text + (f" (n {n})" if quantity in STRUCTURE and n < len(rows) else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ensembles", nargs="+", help="LABEL=DIR of a finished ensemble")
    ap.add_argument("--quantities", default=DEFAULT, help=f"comma-separated rows (default {DEFAULT})")
    a = ap.parse_args()
    columns = []
    for spec in a.ensembles:
        label, sep, path = spec.partition("=")
        if not sep or not label or not path:
            sys.exit(f"ensemble_tables.py: argument {spec!r} is invalid: expected LABEL=DIR")
        if not os.path.exists(os.path.join(path, "ensemble.json")):
            sys.exit(f"ensemble_tables.py: argument {spec!r}: {path}/ensemble.json not found (run janssen ensemble first)")
        columns.append((label, *read_ensemble(path)))
    quantities = [q for q in a.quantities.split(",") if q]
    unknown = [q for q in quantities if q not in ESTIMATES + SCALARS + STRUCTURE]
    if unknown:
        sys.exit(f"ensemble_tables.py: --quantities {','.join(unknown)}: expected some of {','.join(ESTIMATES + SCALARS + STRUCTURE)}")
    print("| quantity | " + " | ".join(c[0] for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    print("| estimated / requested | " + " | ".join(
        f"{c[1].get('realizations_estimated', '-')} / {c[1].get('realizations_requested', '-')}" for c in columns) + " |")
    for q in quantities:
        cells = [cell(q, ens, rows, st) for _, ens, rows, st in columns]
        if all(c == "-" for c in cells) and q in STRUCTURE:
            continue  # no structure.json in any ensemble (ellipses): no row
        print(f"| {q} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
