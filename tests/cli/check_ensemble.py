#!/usr/bin/python3
"""End-to-end checks of `janssen ensemble` on the tiny scene (tests/cli/CMakeLists.txt).

usage:
  check_ensemble.py local JANSSEN DIR
      3 realizations, 2 at a time, into DIR; then the same command again, which must redo nothing;
      asserts every output file, finite pooled estimates, the report's sections and figures.
  check_ensemble.py mpi JANSSEN MPIEXEC LOCAL_DIR DIR
      the same ensemble with `mpiexec -np 2` (1 job per rank) into DIR; every result file must be
      byte-identical to LOCAL_DIR's.
  check_ensemble.py resume JANSSEN LOCAL_DIR DIR
      copies LOCAL_DIR to DIR, extends it to 4 realizations, interrupts (SIGINT) the new
      realization's fill after its first checkpoint, reruns: r0000-r0002 up to date, r0003 resumed
      from its checkpoint and complete, the report covers 4.
  check_ensemble.py nofigures JANSSEN LOCAL_DIR DIR HIDE_DIR
      copies LOCAL_DIR to DIR and reruns with matplotlib hidden (PYTHONPATH=HIDE_DIR): the report
      is written and says why it has no figures.
"""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

RESULT_FILES = ["ensemble.json", "realizations.csv", "pooled.csv", "functions_S.csv", "functions_windows.csv",
                "profiles_S.csv", "profiles_windows.csv", "consistency.csv"]
FIGURES = ["fig_ensemble_S.png", "fig_ensemble_KS.png", "fig_ensemble_K.png", "fig_ensemble_estimates.png"]
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(argv, env=ENV, expect=0):
    print("+ " + " ".join(argv), flush=True)
    p = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout, flush=True)
    if expect is not None and p.returncode != expect:
        fail(f"exit code {p.returncode} (expected {expect}): {' '.join(argv)}")
    return p.stdout


def ensemble(janssen, out, realizations=3, jobs=2, extra=()):
    return [janssen, "ensemble", "--scene", "tiny", "--realizations", str(realizations), "--jobs", str(jobs),
            "--out", out, *extra]


def check_outputs(d, realizations, figures=True):
    for f in RESULT_FILES + ["ensemble.md", "timings.json"] + (FIGURES if figures else []):
        if not os.path.isfile(os.path.join(d, f)):
            fail(f"{f} missing in {d}")
    j = json.load(open(os.path.join(d, "ensemble.json")))
    if j["realizations_complete"] != realizations:
        fail(f"ensemble.json: {j['realizations_complete']} complete realizations, expected {realizations}")
    seeds = [r["seed"] for r in j["realizations"]]
    if len(set(seeds)) != len(seeds):
        fail(f"realization seeds not distinct: {seeds}")
    for name in ("kappa_K", "I_K", "mu_m", "mu_I"):
        p = j["pooled"][name]
        if p["n"] < 2 or not all(isinstance(p[k], float) and math.isfinite(p[k]) for k in ("mean", "sd", "se")):
            fail(f"pooled {name} not finite with n >= 2: {p}")
    c = j["consistency"]
    if not c["tested"] or not c["tests"] or c["false_alarm_rate"] != 0.05:
        fail(f"consistency test not done: {c}")
    md = open(os.path.join(d, "ensemble.md")).read()
    for section in ("## Pooled estimates", "## Is the spread between fillings the model's?", "**Verdict:**", "## Figures"):
        if section not in md:
            fail(f"ensemble.md lacks {section!r}")
    for k in range(realizations):
        if not os.path.isfile(os.path.join(d, "realizations", f"r{k:04d}", "filling.h5")):
            fail(f"r{k:04d}/filling.h5 missing")


def local(janssen, d):
    shutil.rmtree(d, ignore_errors=True)
    run(ensemble(janssen, d))
    check_outputs(d, 3)
    again = run(ensemble(janssen, d))
    if again.count("up to date") != 9 or ": running" in again:
        fail("the rerun redid work (expected 3 realizations x 3 stages up to date)")


def mpi(janssen, mpiexec, local_dir, d):
    shutil.rmtree(d, ignore_errors=True)
    # Robust on a fresh CI machine: root allowed, local launch without ssh (plm isolated), shared memory
    # only, no single-copy (CMA needs ptrace rights containers often lack), no binding.
    env = dict(ENV, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_plm="isolated",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_btl="self,vader", OMPI_MCA_pml="ob1",
               OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_hwloc_base_binding_policy="none")
    argv = [mpiexec, "-np", "2"] + (["--allow-run-as-root"] if os.geteuid() == 0 else []) + ["--oversubscribe"]
    out = run(argv + ensemble(janssen, d, jobs=1), env=env)
    if "on each of 2 MPI ranks" not in out or "[rank 1]" not in out:
        fail("the run did not use 2 MPI ranks")
    check_outputs(d, 3)
    for f in RESULT_FILES:
        if open(os.path.join(local_dir, f), "rb").read() != open(os.path.join(d, f), "rb").read():
            fail(f"{f} differs between the local run and the 2-rank MPI run")
    print("2-rank MPI results identical to the local run:", ", ".join(RESULT_FILES))


def resume(janssen, local_dir, d):
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(local_dir, d)
    checkpoint = os.path.join(d, "realizations", "r0003", "filling.h5.checkpoint")
    argv = ensemble(janssen, d, realizations=4, jobs=1, extra=["--checkpoint-every", "0.1"])
    print("+ " + " ".join(argv), flush=True)
    p = subprocess.Popen(argv, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    t0 = time.time()
    while not os.path.exists(checkpoint) and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.02)
    if p.poll() is not None:
        fail("the ensemble ended before the new realization wrote its first checkpoint:\n" + p.stdout.read())
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    print(out)
    if p.returncode == 0 or "interrupted" not in out:
        fail(f"the interrupted run exited with {p.returncode} and did not say it was interrupted")
    if not os.path.exists(checkpoint) or os.path.exists(os.path.join(d, "realizations", "r0003", "filling.h5")):
        fail("the interrupted realization left no checkpoint (or a complete filling)")
    again = run(argv)
    if "[r0003] stage fill: resuming from" not in again:
        fail("the rerun did not resume r0003 from its checkpoint")
    if again.count("up to date") != 9:
        fail("the rerun redid a finished realization")
    check_outputs(d, 4)


def nofigures(janssen, local_dir, d, hide):
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(local_dir, d)
    run(ensemble(janssen, d), env=dict(ENV, PYTHONPATH=hide))
    check_outputs(d, 3, figures=False)
    if any(os.path.exists(os.path.join(d, f)) for f in FIGURES):
        fail("stale figures left although none were drawn")
    if "Figures were not drawn: matplotlib could not be imported" not in open(os.path.join(d, "ensemble.md")).read():
        fail("ensemble.md does not say why it has no figures")


def main():
    mode, args = sys.argv[1], sys.argv[2:]
    {"local": local, "mpi": mpi, "resume": resume, "nofigures": nofigures}[mode](*args)
    print(f"check_ensemble.py {mode}: OK")


if __name__ == "__main__":
    main()
