#!/usr/bin/env python3
"""High-precision reference values for the janssen closed forms (tests/data/*.csv).

Usage:
  gen_reference.py --check      recompute ref_public.csv, ref_asymptotic.csv, ref_moments.csv
                                (the tables shipped in /work/shared/reference, copied here) from
                                their input columns; their printed values are the correctly
                                rounded doubles of the exact values (printed with 21 digits),
                                and every one must equal float() of the value computed here
  gen_reference.py --write      additionally (re)write ref_random.csv (2400 points),
                                ref_random_moments.csv (600 points x n = 1..8) and
                                ref_branches.csv (1200 points with P1 x or P1 h in [1, 3], where
                                the C++ evaluation switches branch), seed 20260913

Method (independent of the double-precision C++ code):
* every value is evaluated with mpmath at 60 and at 120 significant digits and the two must
  agree to 1e-40 relative (the closed forms are exact, so high precision removes the
  cancellation that ruins them in double precision);
* the variance is evaluated twice more, as E S^2 - (E S)^2 from the second-moment formula, at
  200 digits, and must agree with the D-form to 1e-40;
* raw moments E S(x)^n use the partial-fraction sum n! sum_j e^{-Phi(j) x} / prod_{i != j}
  (Phi(i) - Phi(j)) at 400 and 500 digits (which absorbs its catastrophic cancellation), and
  wherever Phi(n) x < 20 also the series n! x^n sum_m (-x)^m h_m(Phi(1..n)) / (n + m)!
  (h_m = complete homogeneous symmetric polynomial); all must agree to 1e-40.
Inputs are written as Python repr(float), so reading them as IEEE doubles gives exactly the
values used here; x + h and x + dx are exact sums of the two doubles. The random tables print
the exact values to 21 significant digits (not rounded to double first).
"""
import argparse
import csv
import math
import os
import random
import sys

from mpmath import mp, mpf

HERE = os.path.dirname(os.path.abspath(__file__))
AGREE = mpf(10) ** -40


def fmt(v):
    return mp.nstr(v, 21, min_fixed=0, max_fixed=1, strip_zeros=False)


def inp(v):
    return repr(float(v))


class Rates:
    """Phi(q) = lambda kappa log1p(q / lambda) at the current precision; lambda = inf: kappa q."""

    def __init__(self, lam, kap):
        self.det = math.isinf(lam)
        self.lam = None if self.det else mpf(lam)
        self.kap = mpf(kap)
        self.P1 = self.phi(1)
        self.P2 = self.phi(2)
        if self.det:
            self.P21, self.D = self.kap, mpf(0)
        else:
            a = self.kap * self.lam
            self.P21 = a * mp.log1p(1 / (self.lam + 1))
            self.D = a * mp.log1p(1 / (self.lam * (self.lam + 2)))

    def phi(self, q):
        if self.det:
            return self.kap * q
        return self.kap * self.lam * mp.log1p(mpf(q) / self.lam)

    def phi_diff(self, i, j):  # Phi(i) - Phi(j)
        if self.det:
            return self.kap * (i - j)
        return self.kap * self.lam * mp.log((self.lam + i) / (self.lam + j))


def psi(c, x):
    return x if c == 0 else -mp.expm1(-c * x) / c


def var_dform(r, x):
    if r.det:
        return mpf(0)
    b = psi(r.P2, x) - 2 * mp.exp(-r.P1 * x) * psi(r.P21, x) + mp.exp(-r.P2 * x) * psi(r.D, x)
    return r.D / r.P1 ** 2 * b


def var_second_moment(r, x):
    if r.det:
        return mpf(0)
    m1 = psi(r.P1, x)
    m2 = 2 * (1 / (r.P1 * r.P2) - mp.exp(-r.P1 * x) / (r.P1 * r.P21) + mp.exp(-r.P2 * x) / (r.P2 * r.P21))
    return m2 - m1 ** 2


def point_values(lam, kap, x, dx, h):
    r = Rates(lam, kap)
    x, dx, h = mpf(x), mpf(dx), mpf(h)
    v = var_dform(r, x)
    ma_var = (var_dform(r, x + h) + (1 - 2 * mp.exp(-r.P1 * h)) * v) / h ** 2
    lo = x if dx >= 0 else x + dx
    return {
        "mean": psi(r.P1, x),
        "var": v,
        "cov": mp.exp(-r.P1 * abs(dx)) * var_dform(r, lo),
        "ma_mean": 1 - mp.exp(-r.P1 * x) * psi(r.P1, h) / h,
        "ma_var": ma_var,
    }


def asymptotic_values(lam, kap, h):
    r = Rates(lam, kap)
    h = mpf(h)
    var_inf = r.D / (r.P1 ** 2 * r.P2)
    return {
        "mean_inf": 1 / r.P1,
        "var_inf": var_inf,
        "cv2_inf": r.D / r.P2,
        "ma_mean_inf": mpf(1),
        "ma_var_inf": 2 / h ** 2 * (1 - mp.exp(-r.P1 * h)) * var_inf,
    }


def moment_partial_fractions(lam, kap, x, n):
    r = Rates(lam, kap)
    if math.isinf(x):
        return mp.factorial(n) / mp.fprod(r.phi(j) for j in range(1, n + 1))
    x = mpf(x)
    if r.det:
        return psi(r.kap, x) ** n
    total = mpf(0)
    for j in range(n + 1):
        den = mpf(1)
        for i in range(n + 1):
            if i != j:
                den *= r.phi_diff(i, j) if i > j else -r.phi_diff(j, i)
        total += mp.exp(-r.phi(j) * x) / den
    return mp.factorial(n) * total


def moment_series(lam, kap, x, n):
    r = Rates(lam, kap)
    x = mpf(x)
    z = [r.phi(j) for j in range(1, n + 1)]
    # h_m(z_1..z_k) = h_m(z_1..z_{k-1}) + z_k h_{m-1}(z_1..z_k), built up one variable at a time
    total = mpf(0)
    m_max = 300 + int(20 * float(z[-1] * x))
    h = [mpf(1)] + [mpf(0)] * m_max
    for zk in z:
        for mm in range(1, m_max + 1):
            h[mm] = h[mm] + zk * h[mm - 1]
    for m in range(m_max + 1):
        total += (-x) ** m * h[m] / mp.factorial(n + m)
    return mp.factorial(n) * x ** n * total


def at(dps, f, *args):
    with mp.workdps(dps):
        return f(*args)


def agree(a, b, what):
    if a == b:
        return
    if abs(a - b) > AGREE * max(abs(a), abs(b)):
        sys.exit(f"gen_reference.py: {what}: {a} and {b} disagree")


def two_precisions(f, args, what):
    lo, hi = at(60, f, *args), at(120, f, *args)
    for k in hi:
        agree(lo[k], hi[k], f"{what} {k} at 60 vs 120 digits")
    return hi


def checked_point(lam, kap, x, dx, h):
    what = f"point lambda={lam} kappa={kap} x={x} dx={dx} h={h}"
    vals = two_precisions(point_values, (lam, kap, x, dx, h), what)
    with mp.workdps(200):
        agree(vals["var"], var_second_moment(Rates(lam, kap), mpf(x)), what + " var D-form vs E S^2 - (E S)^2")
    return vals


def checked_moment(lam, kap, x, n):
    what = f"moment lambda={lam} kappa={kap} x={x} n={n}"
    a = at(400, moment_partial_fractions, lam, kap, x, n)
    b = at(500, moment_partial_fractions, lam, kap, x, n)
    agree(a, b, what + " partial fractions at 400 vs 500 digits")
    if not math.isinf(x) and not math.isinf(lam):
        with mp.workdps(60):
            phin_x = float(Rates(lam, kap).phi(n) * mpf(x))
        if phin_x < 20:
            agree(b, at(200, moment_series, lam, kap, x, n), what + " partial fractions vs series")
    return b


def read_csv(name):
    with open(os.path.join(HERE, name), newline="") as f:
        return list(csv.DictReader(f))


def check_table(name, inputs, compute, outputs):
    """The shipped tables print the double nearest to each exact value (with 21 digits): require
    every printed value to be exactly the correctly rounded double of the value computed here."""
    rows = read_csv(name)
    worst_ulp = 0.0
    for row in rows:
        vals = compute(*[float(row[k]) for k in inputs])
        for k in outputs:
            exact = vals[k]
            printed = float(row[k])
            if printed != float(exact):
                sys.exit(f"gen_reference.py: {name}: {k} = {row[k]} is not the double nearest to {fmt(exact)} "
                         f"(inputs {[row[i] for i in inputs]})")
            if exact != 0:
                ulp = math.ulp(printed)
                with mp.workdps(60):
                    worst_ulp = max(worst_ulp, float(abs(mpf(printed) - exact) / ulp))
    print(f"{name}: {len(rows)} rows reproduced (every value is the correctly rounded double of the "
          f"high-precision value; largest rounding {worst_ulp:.3f} ulp)")


def log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def write_random(n_points, n_moment_points, seed):
    rng = random.Random(seed)
    cols = ["lambda", "kappa", "x", "dx", "h", "mean", "var", "cov", "ma_mean", "ma_var"]
    with open(os.path.join(HERE, "ref_random.csv"), "w", newline="") as f:
        f.write(",".join(cols) + "\n")
        for i in range(n_points):
            lam = math.inf if i % 20 == 19 else log_uniform(rng, 1e-3, 1e7)
            kap = log_uniform(rng, 0.05, 5)
            x = log_uniform(rng, 1e-6, 1e3)
            dx = log_uniform(rng, 1e-6, 1e2)
            h = log_uniform(rng, 1e-6, 1e2)
            v = checked_point(lam, kap, x, dx, h)
            f.write(",".join([inp(lam), inp(kap), inp(x), inp(dx), inp(h)] + [fmt(v[k]) for k in cols[5:]]) + "\n")
    with open(os.path.join(HERE, "ref_random_moments.csv"), "w", newline="") as f:
        f.write("lambda,kappa,x,n,moment\n")
        for i in range(n_moment_points):
            lam = math.inf if i % 20 == 19 else log_uniform(rng, 1e-3, 1e7)
            kap = log_uniform(rng, 0.05, 5)
            x = math.inf if i % 10 == 9 else log_uniform(rng, 1e-6, 1e3)
            for n in range(1, 9):
                m = checked_moment(lam, kap, x, n)
                f.write(",".join([inp(lam), inp(kap), inp(x), str(n), fmt(m)]) + "\n")
    print(f"ref_random.csv: {n_points} points; ref_random_moments.csv: {n_moment_points} x 8 moments")


def write_branches(n_points, seed):
    """Points concentrated where the C++ code switches evaluation branch (P1 x = 2, P1 h = 2)."""
    rng = random.Random(seed + 1)
    cols = ["lambda", "kappa", "x", "dx", "h", "mean", "var", "cov", "ma_mean", "ma_var"]
    written = 0
    with open(os.path.join(HERE, "ref_branches.csv"), "w", newline="") as f:
        f.write(",".join(cols) + "\n")
        while written < n_points:
            lam = log_uniform(rng, 1e-3, 1e7)
            kap = log_uniform(rng, 0.05, 5)
            with mp.workdps(30):
                p1 = float(Rates(lam, kap).P1)
            mode = written % 3  # x at the switch, h at the switch, both
            x = rng.uniform(1, 3) / p1 if mode != 1 else log_uniform(rng, 1e-6, 1e3)
            h = rng.uniform(1, 3) / p1 if mode != 0 else log_uniform(rng, 1e-6, 1e2)
            if not (1e-6 <= x <= 1e3 and 1e-6 <= h <= 1e2):
                continue
            dx = log_uniform(rng, 1e-6, 1e2)
            v = checked_point(lam, kap, x, dx, h)
            f.write(",".join([inp(lam), inp(kap), inp(x), inp(dx), inp(h)] + [fmt(v[k]) for k in cols[5:]]) + "\n")
            written += 1
    print(f"ref_branches.csv: {n_points} points at the branch switches")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="recompute the three shipped tables")
    ap.add_argument("--write", action="store_true", help="also write the random tables")
    ap.add_argument("--points", type=int, default=2400)
    ap.add_argument("--moment-points", type=int, default=600)
    ap.add_argument("--branch-points", type=int, default=1200)
    ap.add_argument("--seed", type=int, default=20260913)
    args = ap.parse_args()
    if not (args.check or args.write):
        ap.error("give --check and/or --write")
    check_table("ref_public.csv", ["lambda", "kappa", "x", "dx", "h"], checked_point,
                ["mean", "var", "cov", "ma_mean", "ma_var"])
    check_table("ref_asymptotic.csv", ["lambda", "kappa", "h"],
                lambda lam, kap, h: two_precisions(asymptotic_values, (lam, kap, h), "asymptotic"),
                ["mean_inf", "var_inf", "cv2_inf", "ma_mean_inf", "ma_var_inf"])
    check_table("ref_moments.csv", ["lambda", "kappa", "x", "n"],
                lambda lam, kap, x, n: {"moment": checked_moment(lam, kap, x, int(n))}, ["moment"])
    if args.write:
        write_random(args.points, args.moment_points, args.seed)
        write_branches(args.branch_points, args.seed)


if __name__ == "__main__":
    main()
