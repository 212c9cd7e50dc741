#!/usr/bin/python3
"""The paper's Fig 5 from a pipeline output folder, with the janssen Python module.

usage: PYTHONPATH=build/python /usr/bin/python3 examples/fig5_from_pipeline.py DIR [OUT.png]

DIR is the output of `janssen pipeline --scene NAME --out DIR`. The script reads the measured
wall contacts and cross-sections from DIR/profiles.h5 with h5py (the dimensionless tables,
docs/hdf5.md), runs the section-4 estimation with janssen.estimate (the numbers of
DIR/estimates.json), and draws the normal wall stress K S averaged over windows of h = 0.5 R
(the two walls, sum of normal forces / (2 h), units of R gamma) against depth x / R, beside the
model's mean window_mean(p, x, h) / mu_m and mean +- sd, sd = sqrt(window_variance(p, x, h)) / mu_I
(docs/theory.md; paper section 3, eqs 15-16). Writes OUT.png (default DIR/fig5_python.png).
"""
import os
import sys

import h5py
import numpy as np

import janssen

H = 0.5  # the paper's window length, units of R


def main():
    d = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(d, "fig5_python.png")
    with h5py.File(os.path.join(d, "profiles.h5"), "r") as f:
        w, s = f["dimensionless/wall"], f["dimensionless/sections"]
        wall_x, wall_side = w["x"][:], np.where(w["side"][:] == 1, "right", "left")
        wall_normal, wall_shear = w["normal"][:], w["shear"][:]
        sec_x, sec_S = s["x"][:], s["S"][:]

    est = janssen.estimate(wall_x, wall_side, wall_normal, wall_shear, sec_x, sec_S)
    p = janssen.NoiseParameters.from_paper(est["kappa_K"], est["I_K"], est["mu_m"], est["mu_I"])
    print("kappa_K %.4g, I_K %.4g, mu_m %.4g, mu_I %.4g; alpha %.4g (model %.4g)" %
          (est["kappa_K"], est["I_K"], est["mu_m"], est["mu_I"], est["alpha"], p.alpha))

    # Measured K S over windows [a, a + h), a every h/20 (as the pipeline's curves.csv).
    starts = np.arange(max(0.0, sec_x[0]), sec_x[-1] - H, H / 20)
    order = np.argsort(wall_x)
    csum = np.concatenate([[0.0], np.cumsum(wall_normal[order])])
    hi = np.searchsorted(wall_x[order], starts + H)
    lo = np.searchsorted(wall_x[order], starts)
    ks = (csum[hi] - csum[lo]) / (2 * H)

    # The model at the same windows: broadcasting over the window starts.
    mean = janssen.window_mean(p, starts[starts > 0], H) / est["mu_m"]
    sd = np.sqrt(janssen.window_variance(p, starts[starts > 0], H)) / est["mu_I"]
    xm = starts[starts > 0] + H / 2

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(starts + H / 2, ks, color="C0", label="filling (window centre)")
    ax.plot(xm, mean, color="C3", label="model mean")
    ax.plot(xm, mean + sd, "--", color="C3", label="mean +- sd")
    ax.plot(xm, mean - sd, "--", color="C3")
    ax.set_xlabel("depth x / R")
    ax.set_ylabel("K S = sigma_w / (R gamma)")
    ax.set_title("Fig 5: K S (h = %.1f) with the model from the four estimates" % H)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("wrote " + out)


if __name__ == "__main__":
    main()
