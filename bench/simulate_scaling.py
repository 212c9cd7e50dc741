#!/usr/bin/python3
"""Wall time of `janssen simulate` on 1 and 2 threads, and on 1 and 2 MPI ranks, interleaved.

usage: simulate_scaling.py JANSSEN [--rounds 5] [--paths 2097152] [--mpiexec mpiexec] [--no-mpi]

Two workloads at the paper point (kappa 0.297, I 0.045156, depth 10): the plain jump series with a
fixed budget (2^21 paths: relative SE 1e-3 on Var S(10)) and the control variate to the same SE
(--target-se 6.69e-4 on the variance). Every round runs each configuration once, in the same order,
so slow phases of a shared or virtual machine hit all of them alike; prints every run, then the
median wall time per configuration and its speed-up against 1 thread (1 rank). MPI runs use one
thread per rank. docs/benchmarks.md.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time

MPI_ENV = dict(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_plm="isolated",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_btl="self,vader", OMPI_MCA_pml="ob1",
               OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_hwloc_base_binding_policy="none")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("janssen")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--paths", type=int, default=2097152)
    ap.add_argument("--mpiexec", default=shutil.which("mpiexec") or "")
    ap.add_argument("--no-mpi", action="store_true")
    a = ap.parse_args()
    base = [a.janssen, "simulate", "--kappa", "0.297", "--intensity", "0.045156", "--depths", "10",
            "--solver", "series", "--seed", "1"]
    work = {"plain": ["--paths", str(a.paths)],
            "control": ["--target-se", "6.69e-4", "--target-quantity", "var", "--estimator", "control"]}
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    menv = dict(env, **MPI_ENV)
    launcher = [a.mpiexec, "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    configs = [("1 thread", [], ["--threads", "1"], env), ("2 threads", [], ["--threads", "2"], env)]
    if a.mpiexec and not a.no_mpi:
        configs += [("1 rank", launcher + ["-np", "1"], ["--threads", "1"], menv),
                    ("2 ranks", launcher + ["-np", "2"], ["--threads", "1"], menv)]
    times = {(w, c[0]): [] for w in work for c in configs}
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    for r in range(a.rounds):
        for w, extra in work.items():
            for name, pre, threads, e in configs:
                argv = pre + base + extra + threads
                t0 = time.perf_counter()
                p = subprocess.run(argv, env=e, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                wall = time.perf_counter() - t0
                if p.returncode != 0:
                    sys.exit(f"failed ({p.returncode}): {' '.join(argv)}\n{p.stdout}")
                times[(w, name)].append(wall)
                print(f"round {r + 1} {w:<8} {name:<10} {wall:8.3f} s", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    print(f"{'workload':<8} {'run':<10} {'median s':>9} {'min s':>8} {'max s':>8} {'speed-up':>9}")
    for w in work:
        for name, *_ in configs:
            t = times[(w, name)]
            ref = statistics.median(times[(w, "1 rank" if "rank" in name else "1 thread")])
            m = statistics.median(t)
            print(f"{w:<8} {name:<10} {m:9.3f} {min(t):8.3f} {max(t):8.3f} {ref / m:9.2f}")


if __name__ == "__main__":
    main()
