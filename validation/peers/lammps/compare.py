#!/usr/bin/python3
"""The same disk silo in LAMMPS and in janssen: the comparison table of docs/lammps_comparison.md.

LAMMPS side: every LDIR/runK_atoms.dump + runK_pairs.dump (silo_fill.in) is imported, measured,
estimated and its structure measured (outputs beside the dumps, reused when present). janssen side:
every ODIR/realizations/rNNNN/ of `janssen ensemble --scene silo-disks.toml` (filling.h5,
profiles.h5, estimates.json; the structure is measured here). Each quantity: mean over fillings,
standard error sd/sqrt(n), the difference and its standard error sqrt(se1^2 + se2^2), and whether
|difference| <= 2 SE. Estimates are pooled over the fillings whose estimation did not fail.

usage: compare.py JANSSEN LDIR ODIR WIDTH [--markdown OUT.md]
"""
import glob
import json
import math
import os
import subprocess
import sys

import h5py
import numpy as np

DEPTHS = [1.0, 2.0, 3.0, 4.0]  # S(x) at these depths x = depth / R


def run(cmd):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(map(str, cmd))}:\n{r.stdout}{r.stderr}")
    return r.stdout


def measure_one(exe, filling, profiles, estimates, structure):
    if not os.path.exists(profiles):
        run([exe, "measure", filling, "--out", profiles])
    if not os.path.exists(estimates):
        run([exe, "estimate", "--profiles", profiles, "--json", estimates])
    if not os.path.exists(structure):
        run([exe, "structure", filling, "--json", structure])
    row = {}
    with h5py.File(profiles, "r") as f:
        s = f["scalars"].attrs
        W = s["total_weight"]
        row["wall share of the weight"] = (s["wall_shear_left"] + s["wall_shear_right"]) / W
        row["packing fraction"] = s["packing_fraction"]
        row["coordination z"] = s["coordination_number"]
        row["fill height H / R"] = s["top_height"] / s["half_width"]
        row["balance residual / W"] = s["balance_relative"]
        x, S = f["dimensionless/sections/x"][:], f["dimensionless/sections/S"][:]
        for d in DEPTHS:
            if x.size and x[-1] >= d:
                row[f"S(x = {d:g})"] = float(np.interp(d, x, S))
    with open(estimates) as fh:
        e = json.load(fh)
    if e.get("termination") != "failure":
        for k in ("kappa_K", "I_K", "alpha"):
            v = e.get(k)
            if isinstance(v, dict):
                v = v.get("value")
            if v is not None and math.isfinite(v):
                row[k] = v
    with open(structure) as fh:
        st = json.load(fh)
    row["psi6 (local)"] = st["psi6_local"]
    row["psi6 (global)"] = st["psi6_global"]
    row["share of 6-coordinated disks"] = st["six_coordinated"]
    return row


def lammps_rows(exe, ldir, width):
    rows = []
    for atoms in sorted(glob.glob(os.path.join(ldir, "run*_atoms.dump"))):
        base = atoms[: -len("_atoms.dump")]
        filling = base + ".h5"
        if not os.path.exists(filling):
            run([exe, "import-lammps", "--atoms", atoms, "--pairs", base + "_pairs.dump", "--width", width, "--out", filling])
        rows.append(measure_one(exe, filling, base + "_profiles.h5", base + "_estimates.json", base + "_structure.json"))
    return rows


def janssen_rows(exe, odir):
    rows = []
    for d in sorted(glob.glob(os.path.join(odir, "realizations", "r*"))):
        if os.path.exists(os.path.join(d, "profiles.h5")):
            rows.append(measure_one(exe, os.path.join(d, "filling.h5"), os.path.join(d, "profiles.h5"),
                                    os.path.join(d, "estimates.json"), os.path.join(d, "structure.json")))
    return rows


def stats(rows, key):
    v = np.array([r[key] for r in rows if key in r], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, 0
    se = v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else math.nan
    return v.mean(), se, v.size


def main():
    exe, ldir, odir, width = sys.argv[1:5]
    out = sys.argv[sys.argv.index("--markdown") + 1] if "--markdown" in sys.argv else None
    L, J = lammps_rows(exe, ldir, width), janssen_rows(exe, odir)
    keys = []
    for r in L + J:
        for k in r:
            if k not in keys:
                keys.append(k)
    lines = ["| quantity | LAMMPS mean +- SE (n) | janssen mean +- SE (n) | difference +- SE | abs(d) / SE | within 2 SE |",
             "|---|---|---|---|---|---|"]
    for k in keys:
        (m1, s1, n1), (m2, s2, n2) = stats(L, k), stats(J, k)
        d, sd = m2 - m1, math.hypot(s1, s2)
        z = abs(d) / sd if sd > 0 else math.nan
        ok = "yes" if z <= 2 else ("no" if math.isfinite(z) else "-")
        lines.append(f"| {k} | {m1:.4g} +- {s1:.2g} ({n1}) | {m2:.4g} +- {s2:.2g} ({n2}) | {d:+.3g} +- {sd:.2g} | "
                     f"{z:.2f} | {ok} |")
    text = "\n".join(lines) + "\n"
    print(text)
    per = ["", "Per filling (LAMMPS then janssen):", ""]
    for name, rows in (("LAMMPS", L), ("janssen", J)):
        for i, r in enumerate(rows):
            per.append(f"- {name} {i + 1}: " + ", ".join(f"{k} {v:.4g}" for k, v in r.items()))
    print("\n".join(per))
    if out:
        with open(out, "w") as fh:
            fh.write(text + "\n".join(per) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
