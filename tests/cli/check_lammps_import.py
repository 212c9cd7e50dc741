#!/usr/bin/python3
"""The shipped LAMMPS deck on a small silo, imported, measured and estimated (issue 20).

Runs validation/peers/lammps/silo_fill.in with LAMMPS (`lmp` or `lmp_serial`; skipped with exit
code 77 and a message when neither is installed: `./run.sh validate` installs Debian's `lammps`) on
40 disks in an 8 cm silo, then `janssen import-lammps`, `janssen measure` and `janssen estimate
--profiles`. Asserts: the import reproduced LAMMPS' contact forces (it refuses otherwise), the
static balance residual |walls + floor - W| / W of the measured filling is below 1e-3, the number of
particles is the deck's, and the estimation ran (a `failure` termination on so few wall contacts is
a result, recorded in the JSON).

usage: check_lammps_import.py JANSSEN DECK_DIR WORKDIR
"""
import glob
import json
import os
import shutil
import subprocess
import sys

import h5py


def run(cmd, cwd=None):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=cwd)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(map(str, cmd))} exited {r.returncode}:\n{r.stdout[-3000:]}{r.stderr[-3000:]}")
    return r.stdout


def main():
    exe, deck, work = sys.argv[1:4]
    lmp = shutil.which("lmp") or shutil.which("lmp_serial")
    if not lmp:
        print("SKIPPED: LAMMPS (lmp or lmp_serial) is not installed; apt-get install lammps, or ./run.sh validate")
        return 77
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for f in glob.glob(os.path.join(deck, "*.in")):
        shutil.copy(f, work)
    n, width = 40, 0.08
    run([lmp, "-in", "silo_fill.in", "-var", "out", "small", "-var", "N", n, "-var", "width", width, "-var", "seed", 5,
         "-echo", "none", "-screen", "none", "-log", "small.log"], cwd=work)
    with open(os.path.join(work, "small_end.log")) as fh:
        print("LAMMPS:", fh.read().strip())
    print(run([exe, "import-lammps", "--atoms", f"{work}/small_atoms.dump", "--pairs", f"{work}/small_pairs.dump",
               "--width", width, "--out", f"{work}/filling.h5"]), end="")
    print(run([exe, "measure", f"{work}/filling.h5", "--out", f"{work}/profiles.h5", "--csv-dir", work]), end="")
    run([exe, "estimate", "--profiles", f"{work}/profiles.h5", "--json", f"{work}/estimates.json",
         "--bootstrap-samples", "19"])
    with h5py.File(f"{work}/profiles.h5", "r") as f:
        s = f["scalars"].attrs
        balance, particles = float(s["balance_relative"]), int(s["particles"])
    with open(f"{work}/estimates.json") as fh:
        est = json.load(fh)
    failures = []
    if not abs(balance) < 1e-3:
        failures.append(f"static balance residual {balance:.3e} W, expected |.| < 1e-3 W")
    if particles != n:
        failures.append(f"{particles} particles measured, the deck dropped {n}")
    if "termination" not in est:
        failures.append("estimates.json has no termination")
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print(f"LAMMPS silo imported: {particles} disks, balance residual {balance:.2e} W, estimate {est['termination']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
