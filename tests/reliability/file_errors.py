#!/usr/bin/python3
"""File errors of `janssen fill`, `measure`, `estimate` and `moments` (docs/reliability.md).

Usage: file_errors.py JANSSEN WORKDIR TINY_TOML  (TINY_TOML: cli/scenes/tiny.toml)

For each command, each of these must exit non-zero with a message naming the file, and leave no
output (no target file, no temporary beside it), and an existing file untouched:
  unwritable   the output folder is not writable (mode 0555; as root the child runs as `nobody`)
  full disk    RLIMIT_FSIZE below the output's size, SIGXFSZ ignored (write() fails with EFBIG)
  exists       the output exists and --force is not given (its bytes must be unchanged)
  truncated    an HDF5 input cut to half its length
  foreign      an HDF5 input of the wrong kind (profiles.h5 where a filling.h5 is expected, ...)
  not HDF5     a text file where an HDF5 file is expected
The inputs are made first: the tiny scene filled, measured and exported as CSV.
"""
import os
import resource
import shutil
import signal
import stat
import subprocess
import sys

FAILURES = []
SKIPPED = []
CASES = 0
NOBODY_REACHES_BUILD = True  # as root: can `nobody` run the program and reach the work folder?


def run(cmd, limit_bytes=None, as_nobody=False):
    def pre():
        if limit_bytes is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # stays ignored across exec
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
        if as_nobody:
            os.setgid(65534)
            os.setuid(65534)
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    return subprocess.run(cmd, preexec_fn=pre, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def leftovers(path):
    d = os.path.dirname(path) or "."
    base = os.path.basename(path)
    return [f for f in os.listdir(d) if f == base or f.startswith(base + ".tmp.")] if os.path.isdir(d) else []


def expect_error(name, cmd, names, absent=(), unchanged=None, one_line=False, **kw):
    """cmd must fail, stderr must contain every string of `names` (and be one line if one_line), no
    file of `absent` may exist (nor its temporary), and the file `unchanged` must keep its bytes."""
    global CASES
    if kw.get("as_nobody") and not NOBODY_REACHES_BUILD:
        SKIPPED.append(name)
        return
    CASES += 1
    before = open(unchanged, "rb").read() if unchanged else None
    r = run(cmd, **kw)
    problems = []
    if r.returncode == 0:
        problems.append("exit status 0")
    if r.returncode < 0:
        problems.append("killed by signal %d" % -r.returncode)
    for n in names:
        if n not in r.stderr:
            problems.append("stderr does not name %s" % n)
    if one_line and len(r.stderr.strip().splitlines()) != 1:
        problems.append("stderr has %d lines, expected one" % len(r.stderr.strip().splitlines()))
    for a in absent:
        if leftovers(a):
            problems.append("left %s" % leftovers(a))
    if unchanged and open(unchanged, "rb").read() != before:
        problems.append("%s was modified" % unchanged)
    status = "ok" if not problems else "FAIL (" + "; ".join(problems) + ")"
    print("%-48s %s | %s" % (name, status, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""))
    if problems:
        FAILURES.append(name)


def main():
    janssen, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    os.chmod(work, 0o755)
    root = os.getuid() == 0
    if root:  # the unwritable-folder cases run the program as `nobody`, which needs every parent folder
        global NOBODY_REACHES_BUILD
        try:
            NOBODY_REACHES_BUILD = run([janssen, "--version"], as_nobody=True).returncode == 0 and \
                run(["/usr/bin/test", "-x", work], as_nobody=True).returncode == 0
        except OSError:
            NOBODY_REACHES_BUILD = False
    ro = os.path.join(work, "readonly")
    os.makedirs(ro)
    os.chmod(ro, stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH | stat.S_IXOTH)

    # Inputs: a complete tiny filling, its profiles and CSV files; a points CSV; broken variants.
    filling, profiles, csv = (os.path.join(work, n) for n in ("filling.h5", "profiles.h5", "csv"))
    for cmd in ([janssen, "fill", "--scene", "tiny", "--out", filling],
                [janssen, "measure", filling, "--out", profiles, "--csv-dir", csv]):
        r = run(cmd)
        if r.returncode != 0:
            sys.exit("file_errors: setup failed: %s\n%s" % (" ".join(cmd), r.stderr))
    points = os.path.join(work, "points.csv")
    with open(points, "w") as f:
        f.write("lambda,kappa,x,dx,h\n1,2,0.5,0.5,0.5\n2,1,1.5,0.5,0.5\n")
    data = open(filling, "rb").read()
    truncated = os.path.join(work, "truncated.h5")
    open(truncated, "wb").write(data[: len(data) // 2])
    cut = "truncated: %d of %d bytes" % (len(data) // 2, len(data))  # the one-line error of a truncated file
    said = {"truncated": [cut]}
    text = os.path.join(work, "text.h5")
    open(text, "w").write("not an HDF5 file\n")
    for p in os.listdir(work):
        os.chmod(os.path.join(work, p), 0o755 if os.path.isdir(os.path.join(work, p)) else 0o644)
    os.chmod(ro, 0o555)
    for p in os.listdir(csv):
        os.chmod(os.path.join(csv, p), 0o644)

    out = os.path.join(work, "out")
    os.makedirs(out)
    os.chmod(out, 0o777)  # writable by the `nobody` child of the read-only-folder cases
    o = lambda n: os.path.join(out, n)  # noqa: E731
    rw = lambda n: os.path.join(ro, n)  # noqa: E731
    exists = o("exists.bin")
    open(exists, "wb").write(b"precious\n")
    # fill cases: the tiny scene with 8 ellipses (the full-disk case runs it to the end)
    small = os.path.join(work, "small.toml")
    with open(sys.argv[3]) as f:
        open(small, "w").write(f.read().replace("count = 40", "count = 8"))
    os.chmod(small, 0o644)

    # fill
    expect_error("fill: unwritable output folder", [janssen, "fill", "--scene", small, "--out", rw("f.h5")],
                 [rw("f.h5")], [rw("f.h5"), rw("f.h5.checkpoint")], as_nobody=root)
    expect_error("fill: full disk", [janssen, "fill", "--scene", small, "--out", o("f.h5")], [o("f.h5")],
                 [o("f.h5"), o("f.h5.checkpoint")], limit_bytes=4096)
    expect_error("fill: existing output without --force", [janssen, "fill", "--scene", small, "--out", exists],
                 [exists, "--force"], unchanged=exists)
    for kind, src in (("truncated", truncated), ("foreign", profiles), ("not HDF5", text)):
        ck = o("r.h5.checkpoint")
        shutil.copy(src, ck)
        expect_error("fill --resume: %s checkpoint" % kind, [janssen, "fill", "--scene", small, "--out", o("r.h5"),
                     "--resume"], [ck] + said.get(kind, []), [o("r.h5")], unchanged=ck, one_line=kind in said)
        os.remove(ck)

    # measure
    expect_error("measure: unwritable output folder", [janssen, "measure", filling, "--out", rw("p.h5")],
                 [rw("p.h5")], [rw("p.h5")], as_nobody=root)
    expect_error("measure: unwritable --csv-dir", [janssen, "measure", filling, "--out", o("p.h5"), "--csv-dir", ro],
                 [ro], [o("p.h5"), rw("wall.csv"), rw("section.csv")], as_nobody=root)
    expect_error("measure: full disk", [janssen, "measure", filling, "--out", o("p.h5"), "--csv-dir", o("c")],
                 [o("p.h5")], [o("p.h5"), o("c/wall.csv"), o("c/section.csv")], limit_bytes=4096)
    expect_error("measure: existing output without --force", [janssen, "measure", filling, "--out", exists],
                 [exists, "--force"], unchanged=exists)
    for kind, src in (("truncated", truncated), ("foreign", profiles), ("not HDF5", text)):
        expect_error("measure: %s input" % kind, [janssen, "measure", src, "--out", o("p.h5")], [src] + said.get(kind, []),
                     [o("p.h5")], one_line=kind in said)

    # estimate
    est = [janssen, "estimate", "--bootstrap-samples", "19", "--wall-csv", os.path.join(csv, "wall.csv"),
           "--section-csv", os.path.join(csv, "section.csv")]
    expect_error("estimate: unwritable output folder", est + ["--json", rw("e.json")], [rw("e.json")],
                 [rw("e.json")], as_nobody=root)
    expect_error("estimate: full disk", est + ["--json", o("e.json")], [o("e.json")], [o("e.json")], limit_bytes=256)
    expect_error("estimate: existing output without --force", est + ["--json", exists], [exists, "--force"],
                 unchanged=exists)
    for kind, src in (("truncated", truncated), ("foreign", filling), ("not HDF5", text)):
        expect_error("estimate --profiles: %s input" % kind, [janssen, "estimate", "--profiles", src, "--json",
                     o("e.json")], [src] + said.get(kind, []), [o("e.json")], one_line=kind in said)

    # moments
    mom = [janssen, "moments", "--input", points, "--output"]
    expect_error("moments: unwritable output folder", mom + [rw("m.csv")], [rw("m.csv")], [rw("m.csv")],
                 as_nobody=root)
    expect_error("moments: full disk", mom + [o("m.csv")], [o("m.csv")], [o("m.csv")], limit_bytes=64)
    expect_error("moments: existing output without --force", mom + [exists], [exists, "--force"], unchanged=exists)
    expect_error("moments: not a CSV input", [janssen, "moments", "--input", truncated, "--output", o("m.csv")],
                 [truncated], [o("m.csv")])

    print("file_errors: %d cases, %d failed%s" % (CASES, len(FAILURES), (": " + ", ".join(FAILURES)) if FAILURES else ""))
    if SKIPPED:
        print("file_errors: %d unwritable-folder cases skipped: running as root, and user nobody cannot reach %s "
              "or %s (a parent folder is not searchable by others): %s" % (len(SKIPPED), janssen, work,
                                                                          ", ".join(SKIPPED)))
    sys.exit(1 if FAILURES else 0)


if __name__ == "__main__":
    main()
