#!/usr/bin/python3
"""Does sleeping change the relaxed filling? (docs/md.md, "Sleeping particles: validation")

For each scene variant (SCENES below: `quick`, 600 ellipses, and `quick` with aspect 1, 600 disks,
with the speed wake rule only or with the force rules too) and each seed,
fills the silo with sleeping off and on (same scene otherwise), measures it and runs the estimation,
then compares the two groups statistic by statistic: the difference of the group means against the
seed-to-seed spread, Welch's t = (mean_on - mean_off) / sqrt(sd_on^2/n_on + sd_off^2/n_off).

  /usr/bin/python3 validation/sleep_validation.py --janssen build/bin/janssen --seeds 1,2,3 \
      --work /tmp/sleepval [--scenes quick-dt4e-5-force,quick-dt5e-5,quick-dt5e-5-force,quick-disks,...] [--jobs 2]

The sleep keys of each variant are spelled out in SCENES (the documented tables used these; the
awake runs of a scene and of its "-force" variant are the same fillings: link the folders).
Runs are cached in --work (a run is skipped when its profiles.h5 and estimate.json exist). Prints a
Markdown table and writes WORK/summary.json. Statistics per filling:
  packing_fraction, coordination_number, wall_load (wall shear left + right over the total weight),
  K_mean (mean wall normal force per wall over the integral of S over the depth, dimensionless),
  S_mean / S_sd in depth bins [x, x + 1) R for x in --depths (the S(x) values on the section grid),
  kappa_K, I_K, mu_m from `janssen estimate --profiles`, and the fill's CPU time.
Each row has Welch's t, its Welch-Satterthwaite degrees of freedom and the two-sided p; a statistic
"fails" when p < 0.05 (the flagged list after each table; with 15 statistics about 0.75 are
expected to fail by chance), and the Bonferroni level 0.05/15 is reported beside it.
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
from scipy import stats as sps

HERE = os.path.dirname(os.path.abspath(__file__))


def scene_text(base, seed, sleep, aspect=None, name=None, fill_dt=None, extra="", allow_unstable=False):
    with open(os.path.join(HERE, "scenes", base + ".toml")) as f:
        t = f.read()
    t = re.sub(r"(?m)^seed = \d+", "seed = %d" % seed, t)
    if name:
        t = re.sub(r'(?m)^name = "[^"]*"', 'name = "%s"' % name, t)
    if aspect is not None:
        t = re.sub(r"(?m)^aspect = [0-9.]+", "aspect = %r" % aspect, t)
    if fill_dt is not None:
        t = re.sub(r"(?m)^fill = [0-9.e+-]+", "fill = %r" % fill_dt, t)
    if allow_unstable:  # skip the engine's time-step check (reproduces runs made before the ellipse fix)
        t = re.sub(r"(?m)^allow_unstable = \w+", "allow_unstable = true", t)
    t = re.sub(r"(?ms)^\[sleep\].*?(?=^\[)", "", t)  # drop a [sleep] table of the base scene
    t += "\n[sleep]\nenabled = %s\n%s" % ("true" if sleep else "false", extra if sleep else "")
    return t


SPEED_ONLY = "force_ratio = 0.0\nwake_force_ratio = 0.0\n"
FORCE_RULES = "force_ratio = 0.2\nwake_force_ratio = 0.2\n"
# name: (base scene file, aspect override, fill time step override [s], extra [sleep] keys, allow_unstable)
# The engine accepts at most 4.92e-5 s for e = 2.25 since the ellipse time-step fix (docs/md.md); the
# variants at 5e-5 s and 7e-5 s (made before it) set allow_unstable = true to run as they did then.
SCENES = {
    # the scenes' fill dt 4e-5 s with the force rules (the built-in `quick` sleep table): sleep only when
    # |F_i| < 0.2 m g, wake when the force changed by 0.2 m g
    "quick-dt4e-5-force": ("quick", None, 4e-5, FORCE_RULES, False),
    # the other paper shapes at their scenes' fill dt (cli/scenes/paper-e*.toml), force rules
    "quick-e1.21-force": ("quick", 1.21, 6.5e-5, FORCE_RULES, False),
    "quick-e3-force": ("quick", 3.0, 3.3e-5, FORCE_RULES, False),
    "quick-e4-force": ("quick", 4.0, 2.8e-5, FORCE_RULES, False),
    # speed wake rule only (force tests off):
    "quick": ("quick", None, 7e-5, SPEED_ONLY, True),           # dt 7e-5 s as built in before the fix (the ellipse pile rings)
    "quick-dt5e-5": ("quick", None, 5e-5, SPEED_ONLY, True),    # dt 5e-5 s
    "quick-disks": ("quick", 1.0, 7e-5, SPEED_ONLY, False),     # 600 disks, dt 7e-5 s (within the disk limit)
    # dt 5e-5 s with the force rules
    "quick-dt5e-5-force": ("quick", None, 5e-5, FORCE_RULES, True),
    "quick-disks-force": ("quick", 1.0, 7e-5, FORCE_RULES, False),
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
    base, aspect, fill_dt, extra, unstable = SCENES[scene]
    d = os.path.join(work, "%s-seed%d-%s" % (scene, seed, "sleep" if sleep else "awake"))
    os.makedirs(d, exist_ok=True)
    prof, est, timing = os.path.join(d, "profiles.h5"), os.path.join(d, "estimate.json"), os.path.join(d, "time.txt")
    if not (os.path.exists(prof) and os.path.exists(est) and os.path.exists(timing)):
        sc = os.path.join(d, "scene.toml")
        with open(sc, "w") as f:
            f.write(scene_text(base, seed, sleep, aspect, scene, fill_dt, extra, unstable))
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
    ap.add_argument("--scenes", default="quick-dt4e-5-force")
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
        print("| statistic | without sleep: mean (sd) | with sleep: mean (sd) | difference | Welch t | df | p |")
        print("|---|---|---|---|---|---|---|")
        summary[sc] = {}
        keys = list(rows[sc][False][0])
        m = len([k for k in keys if not k.startswith("fill_")])  # the statistics of the filling (not its cost)
        failed = []
        for key in keys:
            off = np.array([r[key] for r in rows[sc][False]])
            on = np.array([r[key] for r in rows[sc][True]])
            n0, n1 = len(off), len(on)
            s0 = off.std(ddof=1) if n0 > 1 else float("nan")
            s1 = on.std(ddof=1) if n1 > 1 else float("nan")
            diff = on.mean() - off.mean()
            v0, v1 = s0 ** 2 / n0, s1 ** 2 / n1
            se = math.sqrt(v0 + v1) if n0 > 1 and n1 > 1 else float("nan")
            t = diff / se if se > 0 else float("nan")
            # Welch-Satterthwaite: df = (v0 + v1)^2 / (v0^2 / (n0 - 1) + v1^2 / (n1 - 1))
            df = (v0 + v1) ** 2 / (v0 ** 2 / (n0 - 1) + v1 ** 2 / (n1 - 1)) if se > 0 else float("nan")
            p = float(2 * sps.t.sf(abs(t), df)) if se > 0 else float("nan")
            if not key.startswith("fill_") and p < 0.05:
                failed.append(key)
            summary[sc][key] = {"off": off.tolist(), "on": on.tolist(), "difference": diff, "welch_t": t,
                                "df": df, "p": p}
            print("| %s | %.4g (%.2g) | %.4g (%.2g) | %+.3g | %+.2f | %.1f | %.2g |"
                  % (key, off.mean(), s0, on.mean(), s1, diff, t, df, p))
        below_bonf = [k for k in failed if summary[sc][k]["p"] < 0.05 / m]
        print("\n%s: %d of %d statistics with p < 0.05 (%.2f expected by chance): %s; below the Bonferroni level "
              "0.05/%d = %.2g: %s" % (sc, len(failed), m, 0.05 * m, ", ".join(failed) or "none", m, 0.05 / m,
                                      ", ".join(below_bonf) or "none"))
        summary[sc]["failed_p_0.05"] = failed
        summary[sc]["failed_bonferroni"] = below_bonf
    with open(os.path.join(a.work, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
