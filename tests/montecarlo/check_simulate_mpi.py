#!/usr/bin/python3
"""`janssen simulate` under `mpiexec -np 2` gives the estimates of a local run, bit for bit.

usage: check_simulate_mpi.py JANSSEN MPIEXEC DIR

For the jump series (plain, control variate, randomized truncation), the grid with Richardson
extrapolation and adaptive multilevel, runs the same command locally with 2 threads and with 2 MPI
ranks of 1 thread each, and requires every estimate, SE, closed form, the path count and the stop
reason to be identical (only seconds, threads and ranks may differ); the MPI run must report 2 ranks
and write its outputs once (rank 0). tests/montecarlo/CMakeLists.txt.
"""
import json
import os
import shutil
import subprocess
import sys

ENV = dict(os.environ, OMP_WAIT_POLICY="passive")
# Robust on a fresh CI machine (see tests/cli/check_ensemble.py): root allowed, local launch,
# shared memory only, no single-copy, no binding.
MPI_ENV = dict(ENV, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_plm="isolated",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_btl="self,vader", OMPI_MCA_pml="ob1",
               OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_hwloc_base_binding_policy="none")
RUN_FACTS = {"seconds", "threads", "ranks"}
CASES = {
    "series": ["--solver", "series", "--paths", "30000"],
    "series_target": ["--solver", "series", "--target-se", "2e-3", "--target-quantity", "var"],
    "control": ["--solver", "series", "--estimator", "control", "--paths", "30000"],
    "randomized": ["--solver", "series", "--estimator", "randomized", "--paths", "20000"],
    "richardson": ["--solver", "grid", "--cell", "0.25", "--richardson", "--paths", "20000"],
    "mlmc": ["--solver", "mlmc", "--target-se", "5e-3", "--target-quantity", "var"],
}


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(argv, env):
    print("+ " + " ".join(argv), flush=True)
    p = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout, flush=True)
    if p.returncode != 0:
        fail(f"exit code {p.returncode}: {' '.join(argv)}")
    return p.stdout


def main():
    janssen, mpiexec, d = sys.argv[1:4]
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    launcher = [mpiexec, "-np", "2"] + (["--allow-run-as-root"] if os.geteuid() == 0 else []) + ["--oversubscribe"]
    for name, extra in CASES.items():
        common = [janssen, "simulate", "--kappa", "0.297", "--intensity", "0.045156", "--depths", "1,5,10",
                  "--seed", "3", *extra]
        local, mpi = os.path.join(d, name + "_local.json"), os.path.join(d, name + "_mpi.json")
        run(common + ["--threads", "2", "--json", local], ENV)
        out = run(launcher + common + ["--threads", "1", "--json", mpi, "--out", os.path.join(d, name + "_mpi.csv")],
                  MPI_ENV)
        if out.count("janssen simulate: solver") != 1 or "on each of 2 MPI ranks" not in out:  # not the progress lines
            fail(f"{name}: expected one table from rank 0 of 2 MPI ranks")
        a, b = json.load(open(local)), json.load(open(mpi))
        if b["ranks"] != 2 or a["ranks"] != 1:
            fail(f"{name}: ranks {a['ranks']} (local) and {b['ranks']} (MPI), expected 1 and 2")
        for key in sorted(set(a) | set(b)):
            if key not in RUN_FACTS and a.get(key) != b.get(key):
                fail(f"{name}: {key} differs: local {a.get(key)} against MPI {b.get(key)}")
        leftovers = [f for f in os.listdir(d) if ".tmp." in f]
        if leftovers:
            fail(f"{name}: temporary files left: {leftovers}")
        print(f"{name}: 2 MPI ranks identical to the local 2-thread run ({a['paths']} paths)")


if __name__ == "__main__":
    main()
