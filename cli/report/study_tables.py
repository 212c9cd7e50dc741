#!/usr/bin/python3
"""Compact markdown tables of a finished study (`janssen study`, docs/studies.md), from DIR/study.json.

usage: study_tables.py DIR [--quantities kappa_K,I_K,...] [--levels-only | --effects-only]

Prints two tables on stdout:
- levels: per level, ok / R, failed, and the pooled value +- SE of each quantity ("(n k)" where only
  k of the ok realizations have a finite value, e.g. a fit that ran away);
- effects: per level (but the baseline) and quantity, the paired difference to the baseline
  d +- SE(d) and its Holm-adjusted p; **bold** where |d| > 2 SE(d), a dagger where p_holm < 0.05.
Run with Debian's /usr/bin/python3 (standard library only).
"""
import argparse
import json
import math
import os
import sys

DEFAULT = "kappa_K,I_K,I_K_grain,mu_m,mu_I,alpha,walls_share,S_floor,floor_layer_wall_share,packing_fraction,max_overlap_over_b"


def fmt(v, digits=3):
    if not isinstance(v, (int, float)) or not math.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    e = math.floor(math.log10(abs(v)))
    return f"{v:.{max(0, digits - 1 - e)}f}" if -4 <= e < 4 else f"{v:.{digits - 1}e}"


def fmt_pm(value, se):
    """value +- se, value to the se's second significant digit."""
    if not isinstance(se, (int, float)) or not math.isfinite(se) or se <= 0:
        return fmt(value)
    d = max(0, 1 - math.floor(math.log10(se)))
    return f"{value:.{d}f} ± {se:.{d}f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--quantities", default=DEFAULT)
    ap.add_argument("--levels-only", action="store_true")
    ap.add_argument("--effects-only", action="store_true")
    a = ap.parse_args()
    with open(os.path.join(a.dir, "study.json")) as f:
        study = json.load(f)
    qs = [q for q in a.quantities.split(",") if any(q in l["pooled"] for l in study["levels"])]
    R = study["realizations"]
    if not a.effects_only:
        print("| level | ok / R | failed | " + " | ".join(qs) + " |")
        print("|---|---|---|" + "---|" * len(qs))
        for l in study["levels"]:
            cells = []
            for q in qs:
                p = l["pooled"].get(q)
                c = fmt_pm(p["value"], p.get("se")) if p else "-"
                if p and p.get("n", 0) < l["ok"]:
                    c += f" (n {p.get('n', 0)})"  # the realizations with a finite value
                cells.append(c)
            print(f"| `{l['name']}` | {l['ok']} / {R} | {l['failed']} | " + " | ".join(cells) + " |")
        print()
    if not a.levels_only:
        comp = {(c["level"], c["parameter"]): c for c in study["comparisons"]}
        print(f"Paired differences to the baseline `{study['baseline']}` (d ± SE(d), Holm p over "
              f"{study.get('holm_family', '?')} tests; **bold**: |d| > 2 SE; †: p_holm < 0.05)")
        print()
        print("| level | pairs | " + " | ".join(qs) + " |")
        print("|---|---|" + "---|" * len(qs))
        for l in study["levels"]:
            if l["name"] == study["baseline"]:
                continue
            cells, pairs = [], 0
            for q in qs:
                c = comp.get((l["name"], q))
                if not c or not isinstance(c.get("difference"), (int, float)):
                    cells.append("-")
                    continue
                pairs = max(pairs, c.get("pairs", 0))
                s = fmt_pm(c["difference"], c["se"])
                if c.get("beyond_2se"):
                    s = f"**{s}**"
                ph = c.get("p_holm")
                s += f" ({fmt(ph, 2)}{' †' if isinstance(ph, (int, float)) and ph < 0.05 else ''})"
                cells.append(s)
            print(f"| `{l['name']}` | {pairs} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
