#!/usr/bin/python3
"""Disk throughput of janssen::md against LAMMPS on settled beds of the same model (issue 17 row 1).

usage: lammps_compare.py MD_BENCHMARK [MD_BENCHMARK ...] [--lmp lmp] [--particles 2601] [--steps 20000]
                         [--rounds 3] [--work DIR] [--ellipses M]

Copies bench/lammps/*.in into DIR (default a temporary folder), settles the LAMMPS bed once
(`lmp -in settle.in -var N N`), then runs, interleaved, `lmp -in bench.in -var N N -var steps S` and
each `MD_BENCHMARK --shape disk --particles N --steps S --threads 1 --bed DIR/md_bed_N.h5` (the bed is
settled by the first binary on the first round and reused by all). Prints per round and the medians:
LAMMPS particle-steps per second = N S / Loop time (and its % CPU), ours the `particle_steps_per_second:`
line, and the ratio; the last line `ratio_to_lammps:` is the first binary's. Two binaries (e.g. a build
of main and a branch) are so timed side by side on the same beds.
--ellipses M: each round also runs `MD_BENCHMARK --shape ellipse --aspect 2.25 --particles M --steps S/2
--threads 1 --bed DIR/md_ell_M.bed` and prints the disk / ellipse rate ratio (the ellipse cost per
particle-step in disk steps).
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
    ap.add_argument("md_benchmark", nargs="+", help="path(s) of build/bench/md_benchmark")
    ap.add_argument("--lmp", default="lmp", help="LAMMPS binary (Debian: lmp)")
    ap.add_argument("--particles", type=int, default=2601)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--work", default=None, help="scratch folder (default: a new temporary one)")
    ap.add_argument("--ellipses", type=int, default=0, help="also time M ellipses (e = 2.25) per round; 0: no")
    a = ap.parse_args()
    bins = [os.path.abspath(b) for b in a.md_benchmark]
    for b in bins:
        if not os.access(b, os.X_OK):
            sys.exit(f"lammps_compare.py: MD_BENCHMARK {b}: not an executable (build with -DJANSSEN_BUILD_BENCHMARKS=ON)")
    if a.particles < 1 or a.steps < 1 or a.rounds < 1 or a.ellipses < 0:
        sys.exit("lammps_compare.py: --particles, --steps and --rounds must be at least 1, --ellipses at least 0")
    if shutil.which(a.lmp) is None:
        sys.exit(f"lammps_compare.py: --lmp {a.lmp}: not found (Debian: apt-get install lammps)")
    work = os.path.abspath(a.work or tempfile.mkdtemp(prefix="lammps_compare_"))
    os.makedirs(work, exist_ok=True)
    for deck in glob.glob(os.path.join(HERE, "lammps", "*.in")):
        shutil.copy(deck, work)
    n, s = str(a.particles), str(a.steps)
    if not os.path.exists(os.path.join(work, f"bed_{n}.restart")):
        out = run([a.lmp, "-in", "settle.in", "-var", "N", n, "-log", "settle.log"], work)
        m = re.search(r"settled: ke per disk (\S+) J", out)
        print(f"LAMMPS bed settled: KE per disk {m.group(1) if m else '?'} J")
    md_bed = os.path.join(work, f"md_bed_{n}.h5")
    ell_bed = os.path.join(work, f"md_ell_{a.ellipses}.bed")
    rate = lambda out: float(re.search(r"^particle_steps_per_second: (\S+)$", out, re.M).group(1))
    lmp_rates, lmp_cpu = [], []
    our_rates, ell_rates = [[] for _ in bins], [[] for _ in bins]
    for r in range(a.rounds):
        out = run([a.lmp, "-in", "bench.in", "-var", "N", n, "-var", "steps", s, "-log", "bench.log"], work)
        loop = float(re.search(r"Loop time of (\S+) on", out).group(1))
        cpu = re.search(r"(\S+)% CPU use", out)
        lmp_contacts = re.search(r"bed contacts: (\S+)", out)
        lmp_rates.append(a.particles * a.steps / loop)
        lmp_cpu.append(float(cpu.group(1)) if cpu else float("nan"))
        line = (f"round {r + 1}: LAMMPS {lmp_rates[-1]:.3e} p-steps/s ({lmp_cpu[-1]:.1f}% CPU, "
                f"{lmp_contacts.group(1) if lmp_contacts else '?'} contacts)")
        for b, binary in enumerate(bins):
            out = run([binary, "--shape", "disk", "--particles", n, "--steps", s, "--threads", "1", "--bed", md_bed], work)
            ours = rate(out)
            contacts = re.search(r"^contacts: (\S+)$", out, re.M)
            our_rates[b].append(ours)
            line += (f"; md[{b}] {ours:.3e} ({contacts.group(1) if contacts else '?'} contacts), "
                     f"ratio {ours / lmp_rates[-1]:.2f}")
            if a.ellipses:
                out = run([binary, "--shape", "ellipse", "--aspect", "2.25", "--particles", str(a.ellipses),
                           "--steps", str(max(1, a.steps // 2)), "--threads", "1", "--bed", ell_bed], work)
                ell_rates[b].append(rate(out))
                line += f", ellipses {ell_rates[b][-1]:.3e} (disk/ellipse {ours / ell_rates[b][-1]:.2f})"
        print(line, flush=True)
    lm = statistics.median(lmp_rates)
    for b, binary in enumerate(bins):
        om = statistics.median(our_rates[b])
        print(f"median over {a.rounds} rounds, md[{b}] = {binary}: LAMMPS {lm:.3e}, janssen::md {om:.3e} "
              f"particle-steps/s; ratio {om / lm:.2f}")
        if a.ellipses:
            em = statistics.median(ell_rates[b])
            per_round = statistics.median(d / e for d, e in zip(our_rates[b], ell_rates[b]))
            print(f"  ellipses e = 2.25: {em:.3e} particle-steps/s; disk/ellipse ratio of medians {om / em:.2f}, "
                  f"median of per-round ratios {per_round:.2f}")
    print(f"ratio_to_lammps: {statistics.median(our_rates[0]) / lm:.3f}")


if __name__ == "__main__":
    main()
