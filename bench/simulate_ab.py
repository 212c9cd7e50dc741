#!/usr/bin/python3
"""Two `janssen` builds side by side on the Monte Carlo row of docs/benchmarks.md, interleaved.

usage: simulate_ab.py BEFORE AFTER [--rounds 5] [--paths 2097152] [--threads 2]

Runs `janssen simulate --kappa 0.297 --intensity 0.045156 --depths 10 --solver series --seed 1
--paths N --threads T` with each binary once per round (order alternating between rounds, so slow
phases of a shared machine hit both alike); prints every run's wall and CPU (user + sys) time, the
load average before and after, then the medians and the ratio before / after. docs/benchmarks.md.
"""
import argparse
import os
import statistics
import subprocess
import time


def run(binary, args):
    cmd = [binary, "simulate", "--kappa", "0.297", "--intensity", "0.045156", "--depths", "10",
           "--solver", "series", "--seed", "1", "--paths", str(args.paths), "--threads", str(args.threads)]
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if status != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out}")
    var = next(line.split()[2] for line in out.splitlines() if line.split()[:2] == ["10", "var"])
    return wall, ru.ru_utime + ru.ru_stime, var


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--paths", type=int, default=2097152)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    res = {"before": [], "after": []}
    for r in range(a.rounds):
        order = ["before", "after"] if r % 2 == 0 else ["after", "before"]
        for name in order:
            wall, cpu, var = run(getattr(a, name), a)
            res[name].append((wall, cpu))
            print(f"round {r + 1} {name:6}: wall {wall:.3f} s, cpu {cpu:.3f} s, Var S(10) = {var}", flush=True)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v)) for k, v in res.items()}
    for k, (w, c) in med.items():
        print(f"median {k:6}: wall {w:.3f} s, cpu {c:.3f} s")
    print(f"before / after: wall {med['before'][0] / med['after'][0]:.2f}x, cpu {med['before'][1] / med['after'][1]:.2f}x")


if __name__ == "__main__":
    main()
