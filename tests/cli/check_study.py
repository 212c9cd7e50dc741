#!/usr/bin/python3
"""End-to-end check of `janssen study` (docs/studies.md) on the tiny scene.

usage: check_study.py JANSSEN OUT_DIR

1. `--set` on an unknown key fails naming it and writes nothing.
2. The done-when study: --vary engine.tangential_slip=reset_to_cap,no_reset, 3 realizations,
   --jobs 2: study.json has the issue's shape with finite values, the same seeds at both levels,
   and comparisons with Holm p-values >= the raw ones.
3. A rerun redoes no stage and gives the same study.json numbers.
"""
import json
import math
import os
import shutil
import subprocess
import sys


def fail(msg):
    print("check_study: FAIL: " + msg)
    sys.exit(1)


def finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def main():
    exe, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    base = ["--scene", "tiny", "--vary", "engine.tangential_slip=reset_to_cap,no_reset", "--realizations", "3",
            "--out", out, "--jobs", "2"]

    r = subprocess.run([exe, "study"] + base + ["--set", "time_step.fil=1e-4"], capture_output=True, text=True)
    if r.returncode == 0 or "time_step.fil" not in r.stderr:
        fail("an unknown --set key must fail naming it: rc %d, stderr %r" % (r.returncode, r.stderr))
    if os.path.exists(out):
        fail("a failed --set must write no output, but %s exists" % out)

    r = subprocess.run([exe, "study"] + base, capture_output=True, text=True)
    if r.returncode != 0:
        fail("study failed: %s\n%s" % (r.stdout[-3000:], r.stderr[-3000:]))
    study = json.load(open(os.path.join(out, "study.json")))
    if study["scene"] != "tiny" or study["realizations"] != 3:
        fail("scene/realizations: %r %r" % (study["scene"], study["realizations"]))
    if [lv["name"] for lv in study["levels"]] != ["engine.tangential_slip=reset_to_cap", "engine.tangential_slip=no_reset"]:
        fail("levels: %r" % [lv["name"] for lv in study["levels"]])
    for lv in study["levels"]:
        if lv["settings"] != {"engine.tangential_slip": lv["name"].split("=")[1]}:
            fail("settings of %s: %r" % (lv["name"], lv["settings"]))
        if not isinstance(lv["ok"], int) or lv["ok"] + lv["failed"] + len(lv["unestimated"]) != 3:
            fail("ok/failed of %s: %r %r" % (lv["name"], lv["ok"], lv["failed"]))
        if lv["ok"] < 2:
            fail("level %s: fewer than 2 estimated realizations (%d)" % (lv["name"], lv["ok"]))
        for q in ["kappa_K", "I_K", "mu_m", "mu_I", "alpha", "walls_share", "packing_fraction", "max_overlap_over_b",
                  "S_floor", "floor_layer_wall_share", "fill_cpu_seconds"]:
            p = lv["pooled"].get(q)
            if q in ("mu_m", "alpha") and p is not None and p["value"] is None and p["n"] == 0:
                continue  # every fit of the level ran away: alpha and mu_m undefined (estimates.json null)
            if p is None or not finite(p["value"]) or not finite(p["se"]):
                fail("level %s: pooled %s not finite: %r" % (lv["name"], q, p))
        if not (0.3 < lv["pooled"]["packing_fraction"]["value"] < 1):
            fail("packing fraction %r" % lv["pooled"]["packing_fraction"])
    if len(study["comparisons"]) == 0:
        fail("no comparisons")
    for c in study["comparisons"]:
        for k in ("level", "baseline", "parameter"):
            if not isinstance(c[k], str):
                fail("comparison key %s: %r" % (k, c))
        for k in ("difference", "se", "p", "p_holm"):
            if not finite(c[k]):
                fail("comparison %s/%s: %s = %r not finite" % (c["level"], c["parameter"], k, c[k]))
        if not (0 <= c["p"] <= c["p_holm"] <= 1):
            fail("p %r and Holm p %r: expected 0 <= p <= p_holm <= 1" % (c["p"], c["p_holm"]))
        if c["baseline"] != "engine.tangential_slip=reset_to_cap" or c["level"] != "engine.tangential_slip=no_reset":
            fail("comparison levels: %r" % c)
        if c["parameter"] == "walls_share" and c["pairs"] != 3:
            fail("walls_share must be compared over all 3 seeds: %r" % c)
    # Common random numbers: realization i has the same seed at both levels.
    seeds = {}
    for line in open(os.path.join(out, "study_realizations.csv")).read().splitlines()[1:]:
        level, rest = line[1:].split('",', 1)
        i, seed = rest.split(",")[:2]
        seeds.setdefault(i, set()).add(seed)
    if len(seeds) != 3 or any(len(s) != 1 for s in seeds.values()):
        fail("seeds differ between the levels: %r" % seeds)
    for f in ("study.md", "study_levels.csv", "study_comparisons.csv"):
        if not os.path.getsize(os.path.join(out, f)):
            fail(f + " is empty")

    r = subprocess.run([exe, "study"] + base, capture_output=True, text=True)
    if r.returncode != 0:
        fail("rerun failed: %s" % r.stderr[-2000:])
    if ": running" in r.stdout:
        fail("the rerun redid a stage:\n" + "\n".join(l for l in r.stdout.splitlines() if ": running" in l))
    again = json.load(open(os.path.join(out, "study.json")))
    if again["comparisons"] != study["comparisons"] or [lv["pooled"] for lv in again["levels"]] != [lv["pooled"] for lv in study["levels"]]:
        fail("the rerun changed study.json")
    print("check_study: OK (%d levels, %d comparisons)" % (len(study["levels"]), len(study["comparisons"])))


if __name__ == "__main__":
    main()
