#!/usr/bin/python3
"""Figures of a study (`janssen study`, docs/studies.md), from DIR/study.json.

usage: study_figures.py DIR

One figure per quantity, DIR/fig_study_<quantity>.png: the pooled value of every level with an
error bar of +- 2 SE, the baseline's band dashed. The names written are listed in
DIR/study_figures.txt. Without matplotlib it writes the reason to DIR/figures_note.txt and exits 0
(study.md then says why it has no figures). Run with Debian's /usr/bin/python3.
"""
import json
import math
import os
import sys


def finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "study.json")) as f:
        study = json.load(f)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        with open(os.path.join(d, "figures_note.txt"), "w") as f:
            f.write("No figures: matplotlib is not available to /usr/bin/python3 (%s); install python3-matplotlib.\n" % e)
        return 0
    levels = study["levels"]
    names = [lv["name"] for lv in levels]
    quantities = []
    for lv in levels:
        for q in lv["pooled"]:
            if q not in quantities:
                quantities.append(q)
    written = []
    for q in quantities:
        xs, ys, es = [], [], []
        for k, lv in enumerate(levels):
            p = lv["pooled"].get(q)
            if p and finite(p.get("value")):
                xs.append(k)
                ys.append(p["value"])
                es.append(2 * p["se"] if finite(p.get("se")) else 0.0)
        if not xs:
            continue
        fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(levels) + 2), 4))
        ax.errorbar(xs, ys, yerr=es, fmt="o", capsize=4, label="pooled value +- 2 SE")
        base = levels[0]["pooled"].get(q)
        if base and finite(base.get("value")):
            ax.axhline(base["value"], color="grey", ls="--", lw=1, label="baseline")
            if finite(base.get("se")):
                ax.axhspan(base["value"] - 2 * base["se"], base["value"] + 2 * base["se"], color="grey", alpha=0.15)
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels([n.replace(",", ",\n") for n in names], rotation=30, ha="right", fontsize=7)
        ax.set_ylabel(q)
        ax.set_title("%s by level (%d realizations per level)" % (q, study["realizations"]))
        ax.legend(fontsize=8)
        fig.tight_layout()
        name = "fig_study_%s.png" % q
        fig.savefig(os.path.join(d, name), dpi=110)
        plt.close(fig)
        written.append(name)
    with open(os.path.join(d, "study_figures.txt"), "w") as f:
        f.write("".join(n + "\n" for n in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
