#!/usr/bin/python3
"""Copies a finished pipeline folder without its figures, hides matplotlib, reruns the report script
and asserts that report.md and report.html are still written and say why the figures are missing.

usage: check_report_without_matplotlib.py PIPELINE_DIR REPORT_SCRIPT
"""
import os
import shutil
import subprocess
import sys
import tempfile


def main():
    src, script = sys.argv[1], sys.argv[2]
    hide = os.path.join(os.path.dirname(os.path.abspath(__file__)), "no_matplotlib")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        d = os.path.join(tmp, "run")
        shutil.copytree(src, d, ignore=shutil.ignore_patterns("*.png", "report.*", "*.h5"))
        env = dict(os.environ, PYTHONPATH=hide)
        rc = subprocess.run(["/usr/bin/python3", script, d], env=env).returncode
        if rc != 0:
            failures.append(f"report script exit code {rc}")
        for name in ("report.md", "report.html"):
            p = os.path.join(d, name)
            if not os.path.isfile(p):
                failures.append(f"{name} not written")
            elif "Figures were not drawn: matplotlib could not be imported" not in open(p).read():
                failures.append(f"{name} does not say why the figures are missing")
        if any(f.endswith(".png") for f in os.listdir(d)):
            failures.append("a figure was written although matplotlib was hidden")
    for f in failures:
        print("FAIL:", f)
    print(f"{4 - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
