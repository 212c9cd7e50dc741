#!/usr/bin/env python3
"""Checks DIR/stress_field.csv against DIR/section.csv (issue 18's done-when):
  - the header is X,x,sxx,syy,sxy,K and K = sxx / syy in every row (to 1e-12 relative);
  - at every section depth x with x_min <= x <= (floor depth - floor_layer), the width mean of syy
    (trapezoid rule over the full row X = -1 .. 1, divided by 2) matches S(x) within `tolerance`.
  - with --smooth W (the kernel width / R), S is first smoothed by a Gaussian of sd W on its own
    grid (normalised over the depths present), the discrete form of the exact identity "width
    integral = S smoothed by the kernel's vertical marginal" (raw S fluctuates at the particle
    scale by more than 5%: docs/fields.md);
Usage: check_stress_field.py DIR [--x-min 2] [--floor-layer 0.2] [--tolerance 0.05] [--smooth W]
Prints the worst relative difference; exits 1 on failure."""
import argparse
import csv
import os
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--x-min", type=float, default=2.0)
    ap.add_argument("--floor-layer", type=float, default=0.2, help="depth excluded above the floor, units of R")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--smooth", type=float, default=0.0, help="Gaussian sd / R applied to S first (0: raw S)")
    a = ap.parse_args()
    with open(os.path.join(a.dir, "stress_field.csv")) as f:
        header = f.readline().strip()
        if header != "X,x,sxx,syy,sxy,K":
            print(f"stress_field.csv: header {header!r} is not X,x,sxx,syy,sxy,K")
            return 1
        rows = list(csv.DictReader(f, fieldnames=header.split(",")))
    bad = 0
    by_x = {}
    for r in rows:
        sxx, syy, K = float(r["sxx"]), float(r["syy"]), float(r["K"])
        if not (syy > 0) or abs(K - sxx / syy) > 1e-12 * abs(sxx / syy) + 1e-300:
            bad += 1
        by_x.setdefault(round(float(r["x"]), 9), []).append((float(r["X"]), syy))
    if bad:
        print(f"stress_field.csv: {bad} rows with K != sxx / syy or syy <= 0")
        return 1
    with open(os.path.join(a.dir, "section.csv")) as f:
        sections = [(float(r["x"]), float(r["S"])) for r in csv.DictReader(f)]
    x_floor = max(x for x, _ in sections)
    if a.smooth > 0:
        import math
        raw = sections
        sections = []
        for x, _ in raw:
            w = [(math.exp(-0.5 * ((x - xi) / a.smooth) ** 2), Si) for xi, Si in raw if abs(x - xi) <= 3 * a.smooth]
            sections.append((x, sum(k * v for k, v in w) / sum(k for k, _ in w)))
    worst, checked, failed = 0.0, 0, 0
    for x, S in sections:
        if x < a.x_min or x > x_floor - a.floor_layer:
            continue
        row = sorted(by_x.get(round(x, 9), []))
        if len(row) < 2 or abs(row[0][0] + 1) > 1e-9 or abs(row[-1][0] - 1) > 1e-9:
            print(f"x = {x}: the field row does not span X = -1 .. 1 ({len(row)} nodes)")
            return 1
        integral = sum(0.5 * (row[k][1] + row[k + 1][1]) * (row[k + 1][0] - row[k][0]) for k in range(len(row) - 1))
        rel = abs(integral / 2 - S) / S
        worst = max(worst, rel)
        checked += 1
        if rel > a.tolerance:
            failed += 1
            print(f"x = {x:.3f}: width mean of syy {integral / 2:.6g} vs S {S:.6g} (relative {rel:.3g})")
    print(f"{checked} depths in [{a.x_min}, {x_floor - a.floor_layer:.3f}]: worst relative difference {worst:.4g}, "
          f"{failed} above {a.tolerance}; {len(rows)} rows with K = sxx/syy")
    return 1 if failed or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
