#!/usr/bin/python3
"""A two-way table over levels of several finished studies (`janssen study`) that share their seeds.

usage: factorial_table.py --cell "ROW|COL=DIR|LEVEL" [--cell ...] --reference ROW
                          [--quantities kappa_K,I_K_grain,...]

Each --cell names one level (LEVEL, as in DIR/study_realizations.csv's `level` column) of the study in
DIR and places it at (ROW, COL), so that levels made by different studies on the same realization
seeds (docs/studies.md: common random numbers) form one factorial, e.g. integrator x fill step.
Prints, per quantity, a markdown table of mean +- SE over the realizations (ok / R where some
failed or have no finite value), then the paired differences of every cell to the --reference row
in the same column, d +- SE(d) over the realizations both have, with the two-sided paired t-test's
p-value and Holm's adjustment over all the differences of that quantity; **bold** where |d| > 2
SE(d), a dagger where p_holm < 0.05. Needs Python 3 with scipy (Debian python3-scipy; /usr/bin/python3 here).
"""
import argparse
import csv
import math
import os
import statistics
import sys

from scipy import stats

DEFAULT = "kappa_K,I_K_grain,mu_m,mu_I,alpha,walls_share,packing_fraction,max_overlap_over_b"


def fmt_pm(value, se):
    if value is None or not math.isfinite(value):
        return "-"
    if se is None or not math.isfinite(se) or se <= 0:
        return f"{value:.4g}"
    d = max(0, 1 - math.floor(math.log10(se)))
    return f"{value:.{d}f} ± {se:.{d}f}"


def read_level(path, level):
    rows_path = os.path.join(path, "study_realizations.csv")
    if not os.path.exists(rows_path):
        sys.exit(f"factorial_table.py: {rows_path} not found (a finished `janssen study` folder is expected)")
    with open(rows_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["level"] == level]
    if not rows:
        sys.exit(f"factorial_table.py: level {level!r} not in {rows_path}")
    return {int(r["realization"]): r for r in rows}


def value(row, q):
    try:
        v = float(row.get(q, "nan"))
    except ValueError:
        return None
    return v if math.isfinite(v) and row.get("estimated", "1") == "1" else None


def holm(ps):
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    adj, running = [0.0] * len(ps), 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(ps) - rank) * ps[i]))
        adj[i] = running
    return adj


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cell", action="append", required=True, help="ROW|COL=DIR|LEVEL")
    ap.add_argument("--reference", required=True, help="the ROW the differences are taken to")
    ap.add_argument("--quantities", default=DEFAULT)
    a = ap.parse_args()
    cells, rows_order, cols_order = {}, [], []
    for spec in a.cell:
        key, sep, where = spec.partition("=")
        row, sep1, col = key.partition("|")
        path, sep2, level = where.partition("|")
        if not (sep and sep1 and sep2 and row and col and path and level):
            sys.exit(f"factorial_table.py: --cell {spec!r} is invalid: expected ROW|COL=DIR|LEVEL")
        cells[(row, col)] = read_level(path, level)
        if row not in rows_order:
            rows_order.append(row)
        if col not in cols_order:
            cols_order.append(col)
    if a.reference not in rows_order:
        sys.exit(f"factorial_table.py: --reference {a.reference!r} is not a row of the cells ({', '.join(rows_order)})")
    for q in [q for q in a.quantities.split(",") if q]:
        print(f"\n**{q}** (mean ± SE over realizations)\n")
        print("| | " + " | ".join(cols_order) + " |")
        print("|---|" + "---|" * len(cols_order))
        for r in rows_order:
            out = []
            for c in cols_order:
                cell = cells.get((r, c))
                if cell is None:
                    out.append("not run")
                    continue
                vs = [v for v in (value(x, q) for x in cell.values()) if v is not None]
                m = statistics.fmean(vs) if vs else None
                se = statistics.stdev(vs) / math.sqrt(len(vs)) if len(vs) > 1 else None
                text = fmt_pm(m, se)
                if len(vs) < len(cell):
                    text += f" ({len(vs)} / {len(cell)})"
                out.append(text)
            print(f"| {r} | " + " | ".join(out) + " |")
        diffs = []
        for r in rows_order:
            if r == a.reference:
                continue
            for c in cols_order:
                x, y = cells.get((r, c)), cells.get((a.reference, c))
                if x is None or y is None:
                    continue
                d = [value(x[i], q) - value(y[i], q) for i in sorted(set(x) & set(y))
                     if value(x[i], q) is not None and value(y[i], q) is not None]
                if len(d) < 2:
                    continue
                m, se = statistics.fmean(d), statistics.stdev(d) / math.sqrt(len(d))
                p = 1.0 if se == 0 else 2 * stats.t.sf(abs(m / se), len(d) - 1)
                diffs.append((r, c, m, se, p, len(d)))
        if not diffs:
            continue
        adj = holm([t[4] for t in diffs])
        print(f"\npaired differences to {a.reference} (d ± SE(d), pairs, p, p_holm over the {len(diffs)} of {q})\n")
        print("| | " + " | ".join(cols_order) + " |")
        print("|---|" + "---|" * len(cols_order))
        for r in rows_order:
            if r == a.reference:
                continue
            out = []
            for c in cols_order:
                hit = [(t, h) for t, h in zip(diffs, adj) if t[0] == r and t[1] == c]
                if not hit:
                    out.append("-")
                    continue
                (_, _, m, se, p, n), h = hit[0]
                text = fmt_pm(m, se)
                if abs(m) > 2 * se:
                    text = f"**{text}**"
                out.append(f"{text} ({n}; p {p:.2g}, {h:.2g}{' †' if h < 0.05 else ''})")
            print(f"| {r} | " + " | ".join(out) + " |")


if __name__ == "__main__":
    main()
