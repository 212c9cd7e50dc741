"""Tests of the Python package (run by ctest as python_module_tests; PYTHONPATH=build/python).

The closed forms against the 40-digit tables of tests/data/ within the bounds of
tests/janssen/test_moments_accuracy.cpp; numpy broadcasting; errors; simulate and estimate against
`janssen simulate --json` and `janssen estimate --json` on the same input.
"""
import csv
import json
import math
import os
import pickle
import subprocess

import numpy as np
import pytest

import janssen

DATA = os.environ.get("JANSSEN_TEST_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data"))
EXE = os.environ.get("JANSSEN_EXE")
TINY = os.environ.get("JANSSEN_PIPELINE_TINY")

BOUND_MOMENTS = 4e-15    # mean, var, ma_mean, ma_var (as tests/janssen)
BOUND_COVARIANCE = 4e-14
BOUND_RAW = 1e-13        # E S^n


def table(name):
    with open(os.path.join(DATA, name)) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def peak_relative_error(got, exact):
    got, exact = np.asarray(got), np.asarray(exact)
    assert got.dtype == np.float64
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(exact == 0, np.where(got == 0, 0.0, np.inf), np.abs(got - exact) / np.abs(exact))
    e[np.isnan(e)] = np.inf
    return e.max()


def params_of(t):
    return [janssen.NoiseParameters.from_kappa_lambda(k, l) for k, l in zip(t["kappa"], t["lambda"])]


@pytest.mark.parametrize("name", ["ref_public.csv", "ref_random.csv", "ref_branches.csv"])
def test_closed_forms_equal_the_reference_table_within_the_cpp_bounds(name):
    t = table(name)
    ps = params_of(t)
    # One parameter set per row: evaluate row by row with 0-d input, and check a vectorised call too.
    got = {q: [] for q in ("mean", "var", "cov", "ma_mean", "ma_var")}
    for i, p in enumerate(ps):
        got["mean"].append(janssen.mean(p, t["x"][i]))
        got["var"].append(janssen.variance(p, t["x"][i]))
        got["cov"].append(janssen.covariance(p, t["x"][i], t["dx"][i]))
        got["ma_mean"].append(janssen.window_mean(p, t["x"][i], t["h"][i]))
        got["ma_var"].append(janssen.window_variance(p, t["x"][i], t["h"][i]))
    assert peak_relative_error(np.array(got["mean"]), t["mean"]) <= BOUND_MOMENTS
    assert peak_relative_error(np.array(got["var"]), t["var"]) <= BOUND_MOMENTS
    assert peak_relative_error(np.array(got["cov"]), t["cov"]) <= BOUND_COVARIANCE
    assert peak_relative_error(np.array(got["ma_mean"]), t["ma_mean"]) <= BOUND_MOMENTS
    assert peak_relative_error(np.array(got["ma_var"]), t["ma_var"]) <= BOUND_MOMENTS


def test_raw_moments_equal_the_reference_tables_within_the_cpp_bound():
    for name in ("ref_moments.csv", "ref_random_moments.csv"):
        t = table(name)
        got = []
        for p, x, n in zip(params_of(t), t["x"], t["n"]):
            got.append(janssen.raw_moment_inf(p, n) if math.isinf(x) else janssen.raw_moment(p, x, n))
        assert peak_relative_error(np.array(got), t["moment"]) <= BOUND_RAW, name


def test_limits_equal_the_asymptotic_table():
    t = table("ref_asymptotic.csv")
    ps = params_of(t)
    assert peak_relative_error([janssen.mean_inf(p) for p in ps], t["mean_inf"]) <= BOUND_MOMENTS
    assert peak_relative_error([p.alpha for p in ps], t["mean_inf"]) <= BOUND_MOMENTS
    assert peak_relative_error([janssen.variance_inf(p) for p in ps], t["var_inf"]) <= BOUND_MOMENTS
    assert peak_relative_error([janssen.cv2_inf(p) for p in ps], t["cv2_inf"]) <= BOUND_MOMENTS
    assert peak_relative_error([janssen.window_variance_inf(p, h) for p, h in zip(ps, t["h"])],
                               t["ma_var_inf"]) <= BOUND_MOMENTS


def test_array_calls_equal_scalar_calls_bit_for_bit():
    t = table("ref_random.csv")
    p = janssen.NoiseParameters(kappa=0.297, intensity=0.04516)
    x, dx, h = t["x"], t["dx"], t["h"]
    for f, args in ((janssen.mean, (x,)), (janssen.variance, (x,)), (janssen.covariance, (x, dx)),
                    (janssen.window_mean, (x, h)), (janssen.window_variance, (x, h))):
        arr = f(p, *args)
        assert arr.dtype == np.float64 and arr.shape == x.shape
        one = np.array([f(p, *(a[i] for a in args)) for i in range(0, len(x), 97)])
        assert np.array_equal(arr[::97], one)


def test_broadcasting_gives_numpy_shapes():
    p = janssen.NoiseParameters(kappa=0.3, intensity=0.05)
    x = np.linspace(0.1, 10, 7)
    h = np.array([0.2, 0.5, 0.8])
    assert janssen.window_mean(p, x[:, None], h[None, :]).shape == (7, 3)
    assert janssen.window_variance(p, x[:, None], h).shape == (7, 3)
    assert janssen.covariance(p, 2.0, h).shape == (3,)
    assert janssen.raw_moment(p, x[:, None], np.arange(1, 5)).shape == (7, 4)
    assert janssen.mean(p, x.reshape(7, 1, 1)).shape == (7, 1, 1)
    assert janssen.mean(p, [1.0, 2.0]).shape == (2,)
    s = janssen.mean(p, 2.0)
    assert isinstance(s, np.float64) and np.ndim(s) == 0
    assert janssen.mean(p, np.float32(2.0)) == janssen.mean(p, 2.0)
    assert janssen.mean(p, np.array([], dtype=float)).shape == (0,)
    g = janssen.window_mean(p, x[:, None], h)
    assert g[3, 1] == janssen.window_mean(p, x[3], h[1])
    with pytest.raises(ValueError):
        janssen.window_mean(p, np.ones(3), np.ones(4))  # shapes that do not broadcast


def test_noise_parameters_properties_and_paper_form():
    p = janssen.NoiseParameters(kappa=0.3, intensity=0.05)
    assert p.kappa == 0.3 and p.intensity == 0.05
    assert p.lambda_ == pytest.approx(6.0, rel=1e-15) and p.lam == p.lambda_
    assert p.alpha == janssen.mean_inf(p)
    assert not p.deterministic
    q = janssen.NoiseParameters.from_paper(0.90, 0.25, 0.330, 0.425)  # the paper's Table 2, e = 1.21
    assert q.kappa == pytest.approx(0.90 * 0.330, rel=1e-15)
    assert q.intensity == pytest.approx(0.25 * 0.425 ** 2, rel=1e-15)
    d = janssen.NoiseParameters(kappa=0.5, intensity=0)
    assert d.deterministic and math.isinf(d.lambda_)
    assert d.alpha == pytest.approx(2.0, rel=1e-15)  # classical Janssen: 1 / kappa
    r = pickle.loads(pickle.dumps(p))
    assert (r.kappa, r.lambda_) == (p.kappa, p.lambda_)
    assert "kappa=0.29999999999999999" in repr(p)


def test_bad_input_raises_value_error_naming_the_argument_and_value():
    p = janssen.NoiseParameters(kappa=0.3, intensity=0.05)
    with pytest.raises(ValueError, match=r"janssen::mean: argument x = -1 is invalid"):
        janssen.mean(p, np.array([1.0, -1.0, 2.0]))
    with pytest.raises(ValueError, match=r"argument x = nan"):
        janssen.variance(p, float("nan"))
    with pytest.raises(ValueError, match=r"argument h = 0 is invalid"):
        janssen.window_mean(p, 1.0, 0.0)
    with pytest.raises(ValueError, match=r"argument n = 9 is invalid"):
        janssen.raw_moment(p, 1.0, 9)
    with pytest.raises(ValueError, match=r"argument n = 2.5 is invalid"):
        janssen.raw_moment(p, 1.0, 2.5)
    with pytest.raises(ValueError, match=r"argument kappa = 0 is invalid"):
        janssen.NoiseParameters(kappa=0, intensity=0.1)
    with pytest.raises(ValueError, match=r"argument intensity = -1 is invalid"):
        janssen.NoiseParameters(kappa=1, intensity=-1)
    with pytest.raises(ValueError, match=r"argument mu_m = 0 is invalid"):
        janssen.NoiseParameters.from_paper(0.9, 0.25, 0.0, 0.4)
    with pytest.raises((TypeError, ValueError)):
        janssen.mean(p, "deep")


def test_simulate_returns_arrays_with_standard_errors_near_the_closed_forms():
    p = janssen.NoiseParameters(kappa=0.3, intensity=0.05)
    r = janssen.simulate(p, [0.5, 2.0, 8.0], paths=4000, seed=7, threads=2)
    assert r["paths"] == 4000 and r["solver"].startswith("series")
    for q in ("mean", "var", "ma_mean", "ma_var"):
        assert r[q].dtype == np.float64 and r[q].shape == (3,)
        z = (r[q] - r[q + "_closed_form"]) / r[q + "_se"]
        assert np.all(np.abs(z) < 5), (q, z)  # 5 standard errors: a false alarm ~ 1e-6 per value
    assert np.array_equal(r["mean_closed_form"], janssen.mean(p, r["depths"]))
    with pytest.raises(ValueError, match="exactly one of --paths"):
        janssen.simulate(p, [1.0])
    with pytest.raises(ValueError, match=r"--depths: value -1"):
        janssen.simulate(p, [-1.0], paths=100)
    with pytest.raises(ValueError, match=r"--solver: value euler"):
        janssen.simulate(p, [1.0], paths=100, solver="euler")


@pytest.mark.skipif(not EXE, reason="JANSSEN_EXE (the janssen executable) not set")
def test_simulate_equals_the_command_line_json(tmp_path):
    p = janssen.NoiseParameters(kappa=0.3, intensity=0.05)
    out = tmp_path / "sim.json"
    subprocess.run([EXE, "simulate", "--kappa", "0.3", "--intensity", "0.05", "--depths", "0.5,2,8", "--paths",
                    "3000", "--seed", "11", "--threads", "2", "--json", str(out)], check=True, stdout=subprocess.DEVNULL)
    cli = json.loads(out.read_text())
    py = janssen.simulate(p, [0.5, 2, 8], paths=3000, seed=11, threads=2)
    assert set(cli) == set(py)
    for k, v in cli.items():
        if k == "seconds":
            continue
        if isinstance(v, list):
            assert np.array_equal(np.asarray(v), py[k]), k
        else:
            assert v == py[k], k


def read_columns(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(line for line in f if line.strip() and not line.startswith("#"))]
    return {k: [r[k] for r in rows] for k in rows[0]}


@pytest.mark.skipif(not (EXE and TINY), reason="JANSSEN_EXE and JANSSEN_PIPELINE_TINY (the tiny pipeline) not set")
def test_estimate_equals_the_command_line_json_on_the_same_files(tmp_path):
    wall = read_columns(os.path.join(TINY, "wall.csv"))
    sec = read_columns(os.path.join(TINY, "section.csv"))
    out = tmp_path / "est.json"
    subprocess.run([EXE, "estimate", "--wall-csv", os.path.join(TINY, "wall.csv"), "--section-csv",
                    os.path.join(TINY, "section.csv"), "--json", str(out), "--bootstrap-samples", "49"],
                   check=True, stdout=subprocess.DEVNULL)
    cli = json.loads(out.read_text())
    py = janssen.estimate(np.array(wall["x"], dtype=float), wall["side"], np.array(wall["normal"], dtype=float),
                          np.array(wall["shear"], dtype=float), np.array(sec["x"], dtype=float),
                          np.array(sec["S"], dtype=float), bootstrap_samples=49)
    assert py == cli  # the same serializer on the same numbers: equal to the last bit
    assert janssen.estimate_options()["bootstrap_samples"] == 199  # the command's default
    assert math.isfinite(py["alpha"]) and py["alpha_se"] > 0
    # With R and a b (the width-free intensities I_K_grain) and a depth range, as options of both.
    out2 = tmp_path / "est2.json"
    subprocess.run([EXE, "estimate", "--wall-csv", os.path.join(TINY, "wall.csv"), "--section-csv",
                    os.path.join(TINY, "section.csv"), "--json", str(out2), "--bootstrap-samples", "19",
                    "--half-width", "0.04", "--ab", "1.5e-4", "--top-layer", "0.5"],
                   check=True, stdout=subprocess.DEVNULL)
    py2 = janssen.estimate(wall["x"], wall["side"], wall["normal"], wall["shear"], sec["x"], sec["S"],
                           bootstrap_samples=19, half_width=0.04, ab=1.5e-4, top_layer=0.5)
    assert py2 == json.loads(out2.read_text())
    assert py2 != cli


def test_estimate_rejects_bad_data_and_options_by_name():
    x = np.linspace(0.5, 9.5, 40)
    with pytest.raises(ValueError, match="wall_side\\[1\\] = 'middle'"):
        janssen.estimate(x[:3], ["left", "middle", "right"], [1, 1, 1], [0.1, 0.1, 0.1], x, np.ones_like(x))
    with pytest.raises(ValueError, match="expected equal lengths"):
        janssen.estimate(x[:3], ["left", "right"], [1, 1, 1], [0.1, 0.1, 0.1], x, np.ones_like(x))
    with pytest.raises(ValueError, match="--mu-I-method: value maybe"):
        janssen.estimate(x[:2], ["left", "right"], [1, 1], [0.1, 0.1], x, np.ones_like(x), mu_I_method="maybe")
    with pytest.raises(TypeError, match="unknown option 'blocks'"):
        janssen.estimate(x[:2], ["left", "right"], [1, 1], [0.1, 0.1], x, np.ones_like(x), blocks=3)
    with pytest.raises(ValueError, match="--ab is missing"):
        janssen.estimate(x[:2], ["left", "right"], [1, 1], [0.1, 0.1], x, np.ones_like(x), half_width=0.04)
    with pytest.raises(ValueError, match="--h-grid"):
        janssen.estimate(x[:2], ["left", "right"], [1, 1], [0.1, 0.1], x, np.ones_like(x), h_grid="0.1:x:0.1")
