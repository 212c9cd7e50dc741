#!/usr/bin/python3
"""Wall time of `janssen ensemble` against R (realizations) and J (--jobs), and with 1 and 2 MPI ranks.

usage: ensemble_benchmark.py JANSSEN [--scene tiny] [--realizations 2,4] [--jobs 1,2] [--mpi-realizations 4]
                             [--mpiexec mpiexec] [--work DIR]

Every run starts from an empty folder (nothing up to date). Prints one row per run: wall time, the
CPU time (user + sys) of all child processes, and the speed-up against the J = 1 (or 1-rank) run of
the same R. Fillings use one thread each (OMP_WAIT_POLICY=passive). docs/benchmarks.md.
"""
import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time


def timed(argv, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(argv)}\n{p.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("janssen")
    ap.add_argument("--scene", default="tiny")
    ap.add_argument("--realizations", default="2,4")
    ap.add_argument("--jobs", default="1,2")
    ap.add_argument("--mpi-realizations", type=int, default=4)
    ap.add_argument("--mpiexec", default=shutil.which("mpiexec") or "")
    ap.add_argument("--work", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="ensemble_bench_")
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    print(f"scene {a.scene}; load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'run':<28} {'wall s':>8} {'CPU s':>8} {'speed-up':>9}")
    for R in [int(r) for r in a.realizations.split(",")]:
        base = None
        for J in [int(j) for j in a.jobs.split(",")]:
            out = os.path.join(work, f"R{R}_J{J}")
            shutil.rmtree(out, ignore_errors=True)
            wall, cpu = timed([a.janssen, "ensemble", "--scene", a.scene, "--realizations", str(R), "--jobs", str(J),
                               "--out", out], env)
            base = base or wall
            print(f"{f'R = {R}, J = {J}':<28} {wall:8.2f} {cpu:8.2f} {base / wall:9.2f}", flush=True)
    if a.mpiexec:
        menv = dict(env, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_plm="isolated",
                    OMPI_MCA_btl="self,vader", OMPI_MCA_pml="ob1", OMPI_MCA_btl_vader_single_copy_mechanism="none",
                    OMPI_MCA_hwloc_base_binding_policy="none")
        base = None
        R = a.mpi_realizations
        for P in (1, 2):
            out = os.path.join(work, f"mpi_R{R}_P{P}")
            shutil.rmtree(out, ignore_errors=True)
            argv = [a.mpiexec, "-np", str(P), "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
            wall, cpu = timed(argv + [a.janssen, "ensemble", "--scene", a.scene, "--realizations", str(R), "--jobs", "1",
                                      "--out", out], menv)
            base = base or wall
            print(f"{f'mpiexec -np {P}, R = {R}, J = 1':<28} {wall:8.2f} {cpu:8.2f} {base / wall:9.2f}", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.1f}; outputs in {work}")


if __name__ == "__main__":
    main()
