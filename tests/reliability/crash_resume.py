#!/usr/bin/python3
"""Crash and resume of `janssen fill` (docs/reliability.md).

Usage: crash_resume.py JANSSEN WORKDIR [--scene tiny] [--threads 2] [--kills 5] [--seed 1] [--preload SHIM.so]

1. An uninterrupted `janssen fill` writes ref.h5.
2. The same fill, with a checkpoint every 0.2 wall seconds, is killed with SIGKILL at random moments
   (uniform in [min(0.3, 0.1 t_ref), min(2, 0.9 t_ref)] s after each start, t_ref the wall time of
   step 1, so that the kills land inside the fill on a fast machine too) --kills times; after each kill the checkpoint
   must be a complete state file (it opens and every dataset and attribute reads), then the fill is
   restarted with --resume (or afresh if no checkpoint was written yet). The last run completes.
   Kills that land while a checkpoint is being written are detected by the temporary file
   <out>.checkpoint.tmp.<pid> they leave behind; at least one such kill is required (the kills
   continue, up to 4 x --kills, until one lands inside a write). A kill that lands after the final
   output's rename (before the checkpoint's removal) ends the loop once enough kills have landed:
   the filling is complete. A run that finishes before its kill, or is killed after its output
   before enough kills, must already equal ref.h5; the folder is then emptied and the kills start
   over, so a fast machine cannot end the test before enough kills have landed. --preload (slow_rename.c) holds
   each complete temporary 50 ms before its rename, so that window is wide enough to hit.
3. The final state file must equal ref.h5 bit for bit in every dataset and attribute of /state,
   /progress, /parameters and /scene (provenance - wall time, command line - differs by design).
Exit status 0 on success; a message naming the first difference otherwise.
"""
import argparse
import glob
import os
import random
import signal
import subprocess
import sys
import time

import h5py
import numpy as np


def fail(msg):
    print("crash_resume: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def contents(path):
    """Every dataset and attribute outside the provenance, as name -> bytes (exact comparison)."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            top = name.split("/")[0]
            if top not in ("state", "progress", "parameters", "scene"):
                return
            for k, v in obj.attrs.items():
                out[name + "@" + k] = np.asarray(v).tobytes() if not isinstance(v, (str, bytes)) else str(v).encode()
            if isinstance(obj, h5py.Dataset):
                v = obj[()]
                out[name] = v if isinstance(v, bytes) else np.asarray(v).tobytes()
        f.visititems(visit)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("janssen")
    ap.add_argument("workdir")
    ap.add_argument("--scene", default="tiny")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--kills", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--preload", default="")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.workdir, exist_ok=True)
    for p in glob.glob(os.path.join(a.workdir, "*")):
        os.remove(p)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    base = [a.janssen, "fill", "--scene", a.scene, "--threads", str(a.threads)]
    killed_env = dict(env)
    if a.preload:
        killed_env["LD_PRELOAD"] = a.preload
        # an ASan build wants its runtime first; the shim only wraps rename(2)
        killed_env["ASAN_OPTIONS"] = (env.get("ASAN_OPTIONS", "") + ":verify_asan_link_order=0").lstrip(":")

    ref = os.path.join(a.workdir, "ref.h5")
    t0 = time.monotonic()
    subprocess.run(base + ["--out", ref], check=True, env=env)
    t_ref = time.monotonic() - t0

    out = os.path.join(a.workdir, "run.h5")
    ckpt = out + ".checkpoint"
    kills = mid_write = resumes = 0
    killed_after_output = False
    early = 0  # runs that finished before their kill
    while True:
        resume = os.path.exists(ckpt)
        cmd = base + ["--out", out, "--checkpoint-every", "0.2"] + (["--resume"] if resume else [])
        resumes += resume
        proc = subprocess.Popen(cmd, env=killed_env, stderr=subprocess.PIPE, text=True)
        enough = kills >= a.kills and mid_write > 0
        if kills >= 4 * a.kills or enough:
            _, err = proc.communicate()
            if proc.returncode != 0:
                fail("the final resumed run failed: " + err)
            break
        # A random moment (each run restarts from its checkpoint, so the fill advances between kills).
        time.sleep(rng.uniform(min(0.3, 0.1 * t_ref), min(2.0, 0.9 * t_ref)))
        if proc.poll() is not None:
            _, err = proc.communicate()
            if proc.returncode != 0:
                fail("a run ended with status %d before the kill: %s" % (proc.returncode, err))
            # Finished before the kill landed (a fast machine): the resumed filling must already equal
            # the reference; then start over from an empty folder until enough kills have landed.
            if contents(out) != contents(ref):
                fail("a filling resumed %d times differs from the uninterrupted run" % resumes)
            early += 1
            if early > 4 * a.kills:
                fail("the fill finished before the kill %d times" % early)
            os.remove(out)
            continue
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        temps = glob.glob(out + "*.tmp.*")  # run.h5.checkpoint.tmp.PID or run.h5.tmp.PID
        if temps:
            mid_write += 1
            for t in temps:
                os.remove(t)  # the killed writer's temporary; never read
        if os.path.exists(ckpt):
            try:
                contents(ckpt)  # must open and read completely
            except Exception as e:  # noqa: BLE001 - any failure to read is the finding
                fail("after kill %d the checkpoint %s does not read: %s" % (kills, ckpt, e))
        if os.path.exists(out):
            # The kill landed after the final output's atomic rename, before the checkpoint was
            # removed (fill writes <out>, then removes <out>.checkpoint): the filling is complete.
            killed_after_output = True
            if kills >= a.kills and mid_write > 0:
                break
            # Not enough kills yet (a fast fill): it must equal the reference; then start over.
            if contents(out) != contents(ref):
                fail("a filling killed after its output differs from the uninterrupted run")
            for p in glob.glob(os.path.join(a.workdir, "run.h5*")):
                os.remove(p)
            killed_after_output = False

    if not os.path.exists(out) or (os.path.exists(ckpt) and not killed_after_output):
        fail("the completed run left no %s or a stale checkpoint" % out)
    if mid_write == 0 and not killed_after_output:
        fail("no kill landed inside a checkpoint write in %d kills" % kills)
    r, o = contents(ref), contents(out)
    if sorted(r) != sorted(o):
        fail("different objects: only in ref %s, only in resumed %s" % (sorted(set(r) - set(o)), sorted(set(o) - set(r))))
    for k in sorted(r):
        if r[k] != o[k]:
            fail("%s differs between the uninterrupted and the killed-and-resumed fill" % k)
    print("crash_resume: %d kills (%d inside a checkpoint write), %d resumes, %d runs done before their kill, %d objects "
          "bit-identical to the uninterrupted run (threads %d, reference run %.1f s)"
          % (kills, mid_write, resumes, early, len(r), a.threads, t_ref))


if __name__ == "__main__":
    main()
