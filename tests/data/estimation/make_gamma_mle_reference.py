#!/usr/bin/env python3
"""Reference values for the gamma maximum-likelihood tests (tests/estimation/test_gamma_mle.cpp).

Independent of the C++ code: mpmath at 40 digits, the censored likelihood through
mpmath.gammainc (lower incomplete gamma) / mpmath.gamma, the maximum found by mpmath.findroot on the
gradient obtained by mpmath.diff (numerical differentiation at high precision), standard errors from
the inverse of minus the numerically differentiated Hessian. Values below the detection limit d are
left-censored, as in janssen::estimation::fit_gamma; d = 0 means no censoring.

Run:  python3 make_gamma_mle_reference.py > gamma_mle_reference.txt
Each output line: name d n shape rate shape_se rate_se log_likelihood v_1 ... v_n (values are the
exact decimal strings the C++ test parses).
"""
import random
import mpmath as mp

mp.mp.dps = 40


def dataset(seed, n, shape, scale, zeros=0):
    rng = random.Random(seed)
    vals = ["%.10e" % rng.gammavariate(shape, scale) for _ in range(n)]
    return vals + ["0"] * zeros


def loglik(k, r, obs, n0, d):
    l = mp.mpf(0)
    for y in obs:
        l += k * mp.log(r) - mp.loggamma(k) + (k - 1) * mp.log(y) - r * y
    if n0:
        l += n0 * mp.log(mp.gammainc(k, 0, r * d) / mp.gamma(k))
    return l


def fit(strings, d_given):
    vals = [mp.mpf(s) for s in strings]
    pos = [v for v in vals if v > 0]
    d = mp.mpf(d_given)
    if d == 0 and len(pos) < len(vals):
        d = min(pos)
    obs = [v for v in vals if not (d > 0 and v < d)]
    n0 = len(vals) - len(obs)
    mean = sum(obs) / len(obs)
    s = mp.log(mean) - sum(mp.log(v) for v in obs) / len(obs)
    k0 = mp.findroot(lambda k: mp.log(k) - mp.digamma(k) - s, (3 - s + mp.sqrt((s - 3) ** 2 + 24 * s)) / (12 * s))
    r0 = k0 / mean
    if n0 == 0:
        k, r = k0, r0
    else:
        # Stationary point in (log k, log r), which keeps findroot's steps inside the domain.
        f = lambda u, v: loglik(mp.exp(u), mp.exp(v), obs, n0, d)
        g = lambda u, v: [mp.diff(f, (u, v), (1, 0)), mp.diff(f, (u, v), (0, 1))]
        u, v = mp.findroot(g, (mp.log(k0), mp.log(r0)))
        k, r = mp.exp(u), mp.exp(v)
    f = lambda a, b: loglik(a, b, obs, n0, d)
    H = mp.matrix([[mp.diff(f, (k, r), (2, 0)), mp.diff(f, (k, r), (1, 1))],
                   [mp.diff(f, (k, r), (1, 1)), mp.diff(f, (k, r), (0, 2))]])
    C = (-H) ** -1
    return (d if n0 else mp.mpf(0)), k, r, mp.sqrt(C[0, 0]), mp.sqrt(C[1, 1]), f(k, r)


CASES = [
    ("shape2_n20", dataset(1, 20, 2.0, 0.5), "0"),
    ("shape0.3_n50", dataset(2, 50, 0.3, 3.0), "0"),
    ("shape15_n200", dataset(3, 200, 15.0, 0.06), "0"),
    ("shape1.5_n40_zeros3", dataset(4, 40, 1.5, 0.6, zeros=3), "0"),
    ("shape0.6_n60_limit0.05", dataset(5, 60, 0.6, 1.0), "0.05"),
]

for name, vals, d in CASES:
    dd, k, r, ks, rs, l = fit(vals, d)
    print(name, mp.nstr(dd, 20), len(vals), *(mp.nstr(x, 25) for x in (k, r, ks, rs, l)), *vals)
