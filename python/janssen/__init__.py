"""The stochastic Janssen silo model from Python (docs/python.md, docs/theory.md).

Units: depths x and window lengths h are in units of the silo half-width R; the vertical stress is
S = sigma_v / (R gamma) (gamma the weight density); the wall stress ratio K = sigma_w / sigma_v.
Everything here is dimensionless.

Closed forms (numpy broadcasting over every array argument, float64 out, the GIL released):
    mean(p, x)                E S(x)
    variance(p, x)            Var S(x)
    covariance(p, x, dx)      Cov[S(x), S(x + dx)]
    correlation(p, x, y)      Corr[S(x), S(y)]
    window_mean(p, x, h)      E M_h(x), M_h(x) = (1/h) int_x^{x+h} G S
    window_variance(p, x, h)  Var M_h(x)
    mean_gs(p, x)             E[G S](x)
    raw_moment(p, x, n)       E S(x)^n, n = 1..8
    raw_moment_inf(p, n), window_variance_inf(p, h), mean_inf(p), variance_inf(p), cv2_inf(p)
Bad input raises ValueError with the library's message, which names the function, the argument
and its value, e.g. "janssen::mean: argument x = -1 is invalid: expected ...".

Monte Carlo: simulate(p, depths, paths=..., ...) -> dict of arrays, as `janssen simulate --json`.
Estimation: estimate(wall_x, wall_side, wall_normal, wall_shear, section_x, section_S, **options)
-> dict, the same numbers as `janssen estimate --json` on the same data.
"""
import json as _json
import warnings as _warnings

import numpy as _np

from ._janssen import (NoiseParameters, correlation, covariance, cv2_inf, mean, mean_gs, mean_inf,
                       raw_moment, raw_moment_inf, variance, variance_inf, window_mean, window_variance,
                       window_variance_inf)
from . import _janssen

__all__ = ["NoiseParameters", "mean", "variance", "covariance", "correlation", "window_mean",
           "window_variance", "mean_gs", "raw_moment", "raw_moment_inf", "window_variance_inf",
           "mean_inf", "variance_inf", "cv2_inf", "simulate", "estimate", "estimate_options"]


def simulate(p, depths, paths=None, solver="series", seed=1, threads=1, *, h=0.5, target_se=None,
             max_paths=10000000, estimator="plain", target_quantity="mean", cell=0.0, bias_tol=0.0,
             control_fraction=0.5, richardson=False):
    """Monte Carlo moments of S(x) with standard errors, beside the closed forms.

    The run of `janssen simulate` (same defaults, same solvers, same random streams: the same seed
    and threads give the same numbers as the command). Give exactly one of `paths` (a fixed number
    of paths, >= 2) and `target_se` (stop when the largest standard error of `target_quantity`,
    "mean" or "var", over the depths is <= target_se; at most `max_paths` paths).

    p: NoiseParameters. depths: depths x = depth / R > 0. solver: "series" (jump series, default),
    "grid", "mlmc" (multilevel; `target_se` is its RMSE), "cvode". estimator (series only):
    "plain", "control" (control variate), "randomized" (unbiased truncation). h: window of the
    window moments (units of R). cell: grid/cvode cell (0: 0.05) or mlmc level-0 cell (0: 0.5).
    bias_tol: the series' relative truncation bias (0: a quarter of the relative SE asked for).

    Returns a dict: "depths"; for q in "mean", "var", "ma_mean", "ma_var" (window mean and variance
    over [x, x + h]): q, q + "_se", q + "_closed_form" as float64 arrays over the depths; "h",
    "paths", "solver", "seed", "threads", "ranks", "seconds", "stop_reason".
    """
    d = _np.atleast_1d(_np.asarray(depths, dtype=float))
    if d.ndim != 1:
        raise ValueError("janssen.simulate: argument depths has shape %s: expected a 1-d sequence" % (d.shape,))
    text = _janssen._simulate_json(p, [float(v) for v in d], int(paths or 0), solver, int(seed), int(threads),
                                   float(h), float(target_se or 0.0), int(max_paths), estimator,
                                   target_quantity, float(cell), float(bias_tol), float(control_fraction),
                                   bool(richardson))
    out = _json.loads(text)
    for k, v in out.items():
        if isinstance(v, list):
            out[k] = _np.asarray(v, dtype=float)
    return out


def estimate_options():
    """The options of estimate() with their defaults (those of `janssen estimate`)."""
    s = _janssen._EstimateSettings()
    return {k: getattr(s, k) for k in dir(s) if not k.startswith("_")}


def _grid_text(value):
    if isinstance(value, str):
        return value
    return ",".join(repr(float(v)) for v in _np.atleast_1d(_np.asarray(value, dtype=float)))


def estimate(wall_x, wall_side, wall_normal, wall_shear, section_x, section_S, **options):
    """The paper's section-4 procedure (docs/estimation.md) on wall contacts and cross-sections.

    The same procedure, options and defaults as `janssen estimate` (cli/src/estimate_options.hpp;
    the options are its command-line options with '_' for '-'); the dict is the JSON of
    `janssen estimate --json`, decoded: the same numbers.

    Wall contacts (one entry each, equal lengths): wall_x depth / R (finite); wall_side "left" or
    "right" (or 0, 1); wall_normal normal force F / (R^2 gamma) >= 0; wall_shear wall shear force
    F / (R^2 gamma), positive when the wall holds the material up. Cross-sections: section_x
    depths / R strictly increasing, section_S = sigma_v / (R gamma).

    Options (defaults: the command's, see estimate_options()): h_grid window lengths / R
    ("start:stop:step", a comma list, or a sequence); plateau (lo, hi) of h; bottom_layer, top_layer
    depths / R left out at the bottom and the top; x_min, x_max the depth range / R (replace the
    layers when >= 0); half_width R [m] and ab the grain area a b [m^2] (both, for I_K_grain);
    verdict_samples; jackknife_blocks (0: automatic); bootstrap_samples and seed of the
    goodness-of-fit bootstrap; interval_method "bootstrap" (studentized parametric bootstrap) or
    "jackknife", interval_samples and interval_seed of the interval bootstrap; mu_I_method "auto", "mle" or "sd"; weighting "uniform" or
    "model-variance".

    Returns the summary: "termination", "message", the estimates kappa_K, I_K, mu_m, mu_I, alpha,
    kappa, intensity, lambda each with "<name>_se" and "<name>_interval" (95%), "covariance",
    "window_scan" (one row per h), "plateau", "janssen_fit", "goodness_of_fit", "predictions", ...;
    a value that could not be estimated is None. Raises ValueError for bad data or options,
    TypeError for an unknown option, and RuntimeError when the estimation fails (the command writes
    no JSON then); a partial result (some stage failed) comes with a warning.
    """
    s = _janssen._EstimateSettings()
    for key, value in options.items():
        if key.startswith("_") or not hasattr(s, key):
            raise TypeError("janssen.estimate: unknown option %r (options: %s)" % (key, ", ".join(estimate_options())))
        if key in ("h_grid", "plateau"):
            value = _grid_text(value)
        setattr(s, key, type(getattr(s, key))(value))
    side = wall_side.tolist() if isinstance(wall_side, _np.ndarray) else list(wall_side)
    as1d = lambda a: _np.ascontiguousarray(_np.atleast_1d(_np.asarray(a, dtype=float)).ravel())
    text = _janssen._estimate_json(as1d(wall_x), side, as1d(wall_normal), as1d(wall_shear), as1d(section_x),
                                   as1d(section_S), s)
    out = _json.loads(text)
    if out.get("termination") == "partial":
        _warnings.warn("janssen.estimate: some stages failed: " + str(out.get("message", "")), RuntimeWarning)
    return out
