#!/usr/bin/python3
"""Does sleeping change the relaxed filling? (docs/md.md, "Sleeping particles: validation")

For each scene variant (SCENES below: `quick`, 600 ellipses, and `quick` with aspect 1, 600 disks,
with the speed wake rule only or with the force rules too) and each seed,
fills the silo with sleeping off and on (same scene otherwise), measures it and runs the estimation,
then compares the two groups statistic by statistic: the difference of the group means against the
seed-to-seed spread, Welch's t = (mean_on - mean_off) / sqrt(sd_on^2/n_on + sd_off^2/n_off).

  /usr/bin/python3 validation/sleep_validation.py --janssen build/bin/janssen --seeds 1,2,3 \
      --work /tmp/sleepval [--scenes quick-dt5e-5,quick-dt5e-5-force,quick-disks,quick-disks-force,quick] [--jobs 2]

The sleep keys of each variant are spelled out in SCENES (the documented tables used these; the
awake runs of a scene and of its "-force" variant are the same fillings: link the folders).
Runs are cached in --work (a run is skipped when its profiles.h5 and estimate.json exist). Prints a
Markdown table and writes WORK/summary.json. Statistics per filling:
  packing_fraction, coordination_number, wall_load (wall shear left + right over the total weight),
  K_mean (mean wall normal force per wall over the integral of S over the depth, dimensionless),
  S_mean / S_sd in depth bins [x, x + 1) R for x in --depths (the S(x) values on the section grid),
  kappa_K, I_K, mu_m from `janssen estimate --profiles`, and the fill's CPU time.
"""
import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def scene_text(base, seed, sleep, aspect=None, name=None, fill_dt=None, extra=""):
    with open(os.path.join(HERE, "scenes", base + ".toml")) as f:
        t = f.read()
    t = re.sub(r"(?m)^seed = \d+", "seed = %d" % seed, t)
    if name:
        t = re.sub(r'(?m)^name = "[^"]*"', 'name = "%s"' % name, t)
    if aspect is not None:
        t = re.sub(r"(?m)^aspect = [0-9.]+", "aspect = %r" % aspect, t)
    if fill_dt is not None:
        t = re.sub(r"(?m)^fill = [0-9.e+-]+", "fill = %r" % fill_dt, t)
    t = re.sub(r"(?ms)^\[sleep\].*?(?=^\[)", "", t)  # drop a [sleep] table of the base scene
    t += "\n[sleep]\nenabled = %s\n%s" % ("true" if sleep else "false", extra if sleep else "")
    return t


SPEED_ONLY = "force_ratio = 0.0\nwake_force_ratio = 0.0\n"
SCENES = {  # name: (base scene file, aspect override, fill time step override [s], extra [sleep] keys)
    # speed wake rule only (force tests off):
    "quick": ("quick", None, None, SPEED_ONLY),         # as built in: dt 7e-5 s (the ellipse pile rings, docs/md.md)
    "quick-dt5e-5": ("quick", None, 5e-5, SPEED_ONLY),  # the same at a fill dt the ellipse pile is stable at
    "quick-disks": ("quick", 1.0, None, SPEED_ONLY),    # 600 disks, dt 7e-5 s
    # dt 5e-5 s with the force rules: sleep only when |F_i| < 0.2 m g, wake when the force changed by 0.2 m g
    "quick-dt5e-5-force": ("quick", None, 5e-5, "force_ratio = 0.2\nwake_force_ratio = 0.2\n"),
    "quick-disks-force": ("quick", 1.0, None, "force_ratio = 0.2\nwake_force_ratio = 0.2\n"),
}


def run(cmd, log):
    t0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.time()
    with open(log, "a") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=dict(os.environ, OMP_WAIT_POLICY="passive"))
    if r.returncode != 0:
        raise RuntimeError("failed (%d): %s, see %s" % (r.returncode, " ".join(cmd), log))
    return time.time() - w0


def one(janssen, work, scene, seed, sleep):
    base, aspect, fill_dt, extra = SCENES[scene]
    d = os.path.join(work, "%s-seed%d-%s" % (scene, seed, "sleep" if sleep else "awake"))
    os.makedirs(d, exist_ok=True)
    prof, est, timing = os.path.join(d, "profiles.h5"), os.path.join(d, "estimate.json"), os.path.join(d, "time.txt")
    if not (os.path.exists(prof) and os.path.exists(est) and os.path.exists(timing)):
        sc = os.path.join(d, "scene.toml")
        with open(sc, "w") as f:
            f.write(scene_text(base, seed, sleep, aspect, scene, fill_dt, extra))
        log = os.path.join(d, "log.txt")
        fill = os.path.join(d, "filling.h5")
        # /usr/bin/time reports the fill's own CPU time (threads run in parallel in one pool).
        if not (os.path.exists(fill) and os.path.exists(timing)):
            run(["/usr/bin/time", "-f", "%e %U %S", "-o", timing, janssen, "fill", "--scene", sc, "--out", fill,
                 "--force"], log)
        run([janssen, "measure", fill, "--out", prof, "--force"], log)
        run([janssen, "estimate", "--profiles", prof, "--json", est, "--force"], log)
    return d


def stats(d, depths):
    out = {}
    with h5py.File(os.path.join(d, "profiles.h5"), "r") as f:
        sc = f["/scalars"].attrs
        out["packing_fraction"] = float(sc["packing_fraction"])
        out["coordination_number"] = float(sc["coordination_number"])
        out["wall_load"] = float((sc["wall_shear_left"] + sc["wall_shear_right"]) / sc["total_weight"])
        x = f["/dimensionless/sections/x"][()]
        S = f["/dimensionless/sections/S"][()]
        wn = f["/dimensionless/wall/normal"][()]
        o = np.argsort(x)
        x, S = x[o], S[o]
        out["K_mean"] = float(0.5 * wn.sum() / np.trapz(S, x))
        for lo in depths:
            sel = (x >= lo) & (x < lo + 1)
            out["S_mean[%g,%g)" % (lo, lo + 1)] = float(S[sel].mean())
            out["S_sd[%g,%g)" % (lo, lo + 1)] = float(S[sel].std(ddof=1))
    with open(os.path.join(d, "estimate.json")) as f:
        e = json.load(f)
    for k in ("kappa_K", "I_K", "mu_m"):
        out[k] = float("nan") if e.get(k) is None else float(e[k])
    with open(os.path.join(d, "time.txt")) as f:
        wall, user, sys_ = (float(v) for v in f.read().split()[-3:])
    out["fill_cpu_s"] = user + sys_
    out["fill_wall_s"] = wall
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--janssen", default=os.path.join(HERE, "..", "build", "bin", "janssen"))
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--scenes", default="quick-dt5e-5,quick-dt5e-5-force,quick-disks,quick-disks-force")
    ap.add_argument("--work", default="/tmp/janssen-sleep-validation")
    ap.add_argument("--depths", default="2,4,6,8")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", choices=("both", "awake", "sleep"), default="both",
                    help="run only one group (the table needs both; runs are cached)")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    scenes = a.scenes.split(",")
    depths = [float(v) for v in a.depths.split(",")]
    jobs = [(sc, s, sl) for sc in scenes for s in seeds for sl in (False, True)]
    todo = [j for j in jobs if a.only == "both" or j[2] == (a.only == "sleep")]
    with ThreadPoolExecutor(a.jobs) as pool:
        list(pool.map(lambda j: one(a.janssen, a.work, *j), todo))
    if a.only != "both":
        return 0
    dirs = [one(a.janssen, a.work, *j) for j in jobs]
    rows = {}
    for (sc, s, sl), d in zip(jobs, dirs):
        rows.setdefault(sc, {False: [], True: []})[sl].append(stats(d, depths))
    summary = {}
    for sc in scenes:
        print("\n### %s (%d seeds: %s)\n" % (sc, len(seeds), a.seeds))
        print("| statistic | without sleep: mean (sd) | with sleep: mean (sd) | difference | Welch t |")
        print("|---|---|---|---|---|")
        summary[sc] = {}
        for key in rows[sc][False][0]:
            off = np.array([r[key] for r in rows[sc][False]])
            on = np.array([r[key] for r in rows[sc][True]])
            n0, n1 = len(off), len(on)
            s0 = off.std(ddof=1) if n0 > 1 else float("nan")
            s1 = on.std(ddof=1) if n1 > 1 else float("nan")
            diff = on.mean() - off.mean()
            se = math.sqrt(s0 ** 2 / n0 + s1 ** 2 / n1) if n0 > 1 and n1 > 1 else float("nan")
            t = diff / se if se > 0 else float("nan")
            summary[sc][key] = {"off": off.tolist(), "on": on.tolist(), "difference": diff, "welch_t": t}
            print("| %s | %.4g (%.2g) | %.4g (%.2g) | %+.3g | %+.2f |" % (key, off.mean(), s0, on.mean(), s1, diff, t))
    with open(os.path.join(a.work, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
