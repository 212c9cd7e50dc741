#!/usr/bin/python3
"""Disk throughput of janssen::md against LAMMPS on settled beds of the same model (issue 17 row 1).

usage: lammps_compare.py MD_BENCHMARK [--lmp lmp] [--particles 2601] [--steps 20000] [--rounds 3]
                         [--work DIR]

Copies bench/lammps/*.in into DIR (default a temporary folder), settles the LAMMPS bed once
(`lmp -in settle.in -var N N`), then runs, interleaved, `lmp -in bench.in -var N N -var steps S` and
`MD_BENCHMARK --shape disk --particles N --steps S --threads 1 --bed DIR/md_bed_N.h5` (the bed is
settled on the first round and reused). Prints per round and the medians: LAMMPS particle-steps per
second = N S / Loop time (and its % CPU), ours the `particle_steps_per_second:` line, and the ratio.
Standard library only (Debian's /usr/bin/python3).
"""
import argparse
import glob
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def run(cmd, cwd):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"lammps_compare.py: {' '.join(cmd)} failed (exit {p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return p.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("md_benchmark", help="path of build/bench/md_benchmark")
    ap.add_argument("--lmp", default="lmp", help="LAMMPS binary (Debian: lmp)")
    ap.add_argument("--particles", type=int, default=2601)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--work", default=None, help="scratch folder (default: a new temporary one)")
    a = ap.parse_args()
    a.md_benchmark = os.path.abspath(a.md_benchmark)
    if not os.access(a.md_benchmark, os.X_OK):
        sys.exit(f"lammps_compare.py: MD_BENCHMARK {a.md_benchmark}: not an executable (build with -DJANSSEN_BUILD_BENCHMARKS=ON)")
    if a.particles < 1 or a.steps < 1 or a.rounds < 1:
        sys.exit("lammps_compare.py: --particles, --steps and --rounds must be at least 1")
    if shutil.which(a.lmp) is None:
        sys.exit(f"lammps_compare.py: --lmp {a.lmp}: not found (Debian: apt-get install lammps)")
    work = a.work or tempfile.mkdtemp(prefix="lammps_compare_")
    os.makedirs(work, exist_ok=True)
    for deck in glob.glob(os.path.join(HERE, "lammps", "*.in")):
        shutil.copy(deck, work)
    n, s = str(a.particles), str(a.steps)
    if not os.path.exists(os.path.join(work, f"bed_{n}.restart")):
        out = run([a.lmp, "-in", "settle.in", "-var", "N", n, "-log", "settle.log"], work)
        m = re.search(r"settled: ke per disk (\S+) J", out)
        print(f"LAMMPS bed settled: KE per disk {m.group(1) if m else '?'} J")
    md_bed = os.path.join(work, f"md_bed_{n}.h5")
    lmp_rates, lmp_cpu, our_rates = [], [], []
    for r in range(a.rounds):
        out = run([a.lmp, "-in", "bench.in", "-var", "N", n, "-var", "steps", s, "-log", "bench.log"], work)
        loop = float(re.search(r"Loop time of (\S+) on", out).group(1))
        cpu = re.search(r"(\S+)% CPU use", out)
        lmp_contacts = re.search(r"bed contacts: (\S+)", out)
        lmp_rates.append(a.particles * a.steps / loop)
        lmp_cpu.append(float(cpu.group(1)) if cpu else float("nan"))
        out = run([a.md_benchmark, "--shape", "disk", "--particles", n, "--steps", s, "--threads", "1", "--bed", md_bed], work)
        ours = float(re.search(r"^particle_steps_per_second: (\S+)$", out, re.M).group(1))
        contacts = re.search(r"^contacts: (\S+)$", out, re.M)
        our_rates.append(ours)
        print(f"round {r + 1}: LAMMPS {lmp_rates[-1]:.3e} p-steps/s ({lmp_cpu[-1]:.1f}% CPU, "
              f"{lmp_contacts.group(1) if lmp_contacts else '?'} contacts), "
              f"janssen::md {ours:.3e} ({contacts.group(1) if contacts else '?'} contacts), ratio {ours / lmp_rates[-1]:.2f}")
    lm, om = statistics.median(lmp_rates), statistics.median(our_rates)
    print(f"median over {a.rounds} rounds: LAMMPS {lm:.3e}, janssen::md {om:.3e} particle-steps/s; ratio {om / lm:.2f}")
    print(f"ratio_to_lammps: {om / lm:.3f}")


if __name__ == "__main__":
    main()
