#!/usr/bin/python3
"""Asserts that a pipeline output folder is complete: every estimate key present with a finite
value, the report files and every figure present and non-empty.

With --janssen EXE it also runs `EXE estimate --profiles DIR/profiles.h5` and asserts that its
estimates equal those of the pipeline (which read the 17-digit wall.csv/section.csv: the same numbers).

usage: check_pipeline_output.py DIR [--no-figures] [--janssen EXE]
"""
import json
import math
import os
import subprocess
import sys
import tempfile

KEYS = ["kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda"]
FILES = ["filling.h5", "profiles.h5", "wall.csv", "section.csv", "particles.csv", "forces.csv", "filling.json",
         "estimates.json", "windows.csv", "curves.csv", "predictions.csv", "stages.json", "report.md", "report.html"]
FIGURES = ["fig1_filling.png", "fig_force_network.png", "fig2_K_distribution.png", "fig3_stresses.png",
           "fig4_S.png", "fig5_KS.png", "fig6_K.png", "fig7_mu.png"]


def main():
    d = sys.argv[1]
    figures = "--no-figures" not in sys.argv
    failures = []
    for f in FILES + (FIGURES if figures else []):
        p = os.path.join(d, f)
        if not os.path.isfile(p) or os.path.getsize(p) == 0:
            failures.append(f"missing or empty: {f}")
    est = json.load(open(os.path.join(d, "estimates.json")))
    for k in KEYS:
        for key in (k, k + "_se"):
            v = est.get(key)
            if v is None and est.get(k + "_undefined"):
                continue  # a runaway Janssen fit: undefined, with the reason
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                failures.append(f"estimates.json: {key} = {v!r}, expected a finite number")
    report = open(os.path.join(d, "report.md")).read()
    for section in ("Estimates", "Window scan", "Goodness of fit", "Stage timings"):
        if section not in report:
            failures.append(f"report.md has no section '{section}'")
    stages = json.load(open(os.path.join(d, "stages.json")))
    for s in ("fill", "measure", "estimate", "predict", "report"):
        if s not in stages.get("stages", {}):
            failures.append(f"stages.json has no stage {s}")
    checks = 0
    if "--janssen" in sys.argv:
        exe = sys.argv[sys.argv.index("--janssen") + 1]
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "e.json")
            subprocess.run([exe, "estimate", "--profiles", os.path.join(d, "profiles.h5"), "--json", out],
                           check=True, stdout=subprocess.DEVNULL)
            other = json.load(open(out))
        for k in KEYS:
            checks += 1
            if other.get(k) != est.get(k):
                failures.append(f"estimate --profiles gives {k} = {other.get(k)!r}, the CSV path {est.get(k)!r}")
    for f in failures:
        print("FAIL:", f)
    print(f"{len(FILES) + (len(FIGURES) if figures else 0) + 2 * len(KEYS) + checks - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
