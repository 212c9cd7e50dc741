#!/usr/bin/python3
"""Progress lines of the long commands (cli/src/progress.hpp), on the tiny scene.

usage: check_progress.py JANSSEN_EXE WORK_DIR

1. `janssen fill --scene tiny` with stderr to a file and JANSSEN_PROGRESS_INTERVAL=0.2: at least 3
   plain lines "janssen fill: N/40 particles dropped", N never decreasing, nothing on stdout.
2. The same with --quiet: nothing on stderr.
3. On a terminal (a pty): lines redrawn in place ("\r"), the last ended by a newline.
4. JANSSEN_PROGRESS_INTERVAL=abc: an error naming the variable, exit code 1.
5. `janssen simulate --target-se`: progress lines on stderr; --json identical with and without --quiet
   (but for the wall time).
"""
import json
import os
import pty
import re
import subprocess
import sys


def fail(msg):
    print("check_progress: FAILED: " + msg)
    sys.exit(1)


def main():
    exe, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    env = dict(os.environ, JANSSEN_PROGRESS_INTERVAL="0.2")

    # 1. plain lines in a log
    r = subprocess.run([exe, "fill", "--scene", "tiny", "--out", os.path.join(work, "a.h5"), "--force"],
                       env=env, capture_output=True, text=True)
    if r.returncode != 0:
        fail("fill exited %d: %s" % (r.returncode, r.stderr))
    if r.stdout:
        fail("fill wrote to stdout: %r" % r.stdout[:200])
    lines = [l for l in r.stderr.splitlines() if l.startswith("janssen fill: ")]
    counts = [int(m.group(1)) for l in lines for m in [re.search(r"(\d+)/40 particles dropped", l)] if m]
    if len(counts) < 3 or len(counts) != len(lines):
        fail("expected >= 3 lines 'janssen fill: N/40 particles dropped', got:\n" + r.stderr)
    if counts != sorted(counts) or counts[-1] != 40:
        fail("dropped counts not increasing to 40: %s" % counts)
    if "\r" in r.stderr:
        fail("carriage returns in a log file")
    print("plain: %d lines, dropped %s" % (len(lines), counts))

    # 2. --quiet
    r = subprocess.run([exe, "fill", "--scene", "tiny", "--out", os.path.join(work, "b.h5"), "--force", "--quiet"],
                       env=env, capture_output=True, text=True)
    if r.returncode != 0 or r.stderr or r.stdout:
        fail("fill --quiet: exit %d, stderr %r, stdout %r" % (r.returncode, r.stderr[:200], r.stdout[:200]))
    print("quiet: nothing printed")

    # 3. a terminal
    pid, fd = pty.fork()
    if pid == 0:
        os.execve(exe, [exe, "fill", "--scene", "tiny", "--out", os.path.join(work, "c.h5"), "--force"], env)
    out = b""
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
    _, status = os.waitpid(pid, 0)
    text = out.decode(errors="replace")
    if os.waitstatus_to_exitcode(status) != 0:
        fail("fill on a pty failed:\n" + text)
    redraws = text.count("\r")
    if redraws < 3 or "particles dropped" not in text or "40/40 particles dropped" not in text:
        fail("expected a line redrawn in place on a terminal, got %r" % text[-500:])
    print("terminal: %d redraws" % redraws)

    # 4. a bad interval
    r = subprocess.run([exe, "fill", "--scene", "tiny", "--out", os.path.join(work, "d.h5"), "--force"],
                       env=dict(os.environ, JANSSEN_PROGRESS_INTERVAL="abc"), capture_output=True, text=True)
    if r.returncode != 1 or "JANSSEN_PROGRESS_INTERVAL = 'abc'" not in r.stderr:
        fail("JANSSEN_PROGRESS_INTERVAL=abc: exit %d, %r" % (r.returncode, r.stderr))
    print("bad interval: " + r.stderr.strip())

    # 5. simulate with a target SE
    outs = []
    for quiet in (False, True):
        js = os.path.join(work, "sim%d.json" % quiet)
        cmd = [exe, "simulate", "--kappa", "0.3", "--intensity", "0.05", "--depths", "1,5", "--target-se", "2e-3",
               "--json", js, "--force"] + (["--quiet"] if quiet else [])
        r = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if r.returncode != 0:
            fail("simulate: " + r.stderr)
        plines = [l for l in r.stderr.splitlines() if l.startswith("janssen simulate: ")]
        if quiet and r.stderr:
            fail("simulate --quiet printed on stderr: %r" % r.stderr)
        if not quiet and not plines or not all("paths" in l for l in plines):
            fail("simulate: expected progress lines with paths, got %r" % r.stderr)
        j = json.load(open(js))
        j.pop("seconds")
        outs.append(j)
    if outs[0] != outs[1]:
        fail("simulate --json differs with --quiet")
    print("simulate: progress lines on stderr, JSON unchanged by --quiet")
    print("check_progress: passed")


main()
