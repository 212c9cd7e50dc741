#!/usr/bin/python3
"""Figures and report of one pipeline run (docs/pipeline.md).

Reads the plot-ready files that `janssen pipeline` writes into DIR (all lengths and stresses
dimensionless: x = depth / R, S = sigma_v / (R gamma), forces / (R^2 gamma)):
  filling.json, estimates.json, particles.csv, forces.csv, wall.csv, section.csv,
  moving_averages.csv, predictions.csv, stages.json
and writes DIR/report.md, DIR/report.html (self-contained, figures inlined) and DIR/fig*.png.
If matplotlib cannot be imported the report says so and is still written.

usage: make_report.py DIR
"""
import base64
import csv
import html
import json
import math
import os
import re
import sys

# The paper's Tables 2 and 3 (kappa_K, I_K, mu_m, mu_I by eccentricity e = a/b).
PAPER = {
    1.21: (0.90, 0.25, 0.330, 0.425),
    2.25: (0.70, 0.15, 0.412, 0.528),
    3.00: (0.80, 0.18, 0.458, 0.534),
    4.00: (0.86, 0.71, 0.521, 0.625),
}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def column(rows, name, cast=float):
    return [cast(r[name]) for r in rows]


def fmt(v, digits=4):
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x, digits) for x in v) + "]"
    if not isinstance(v, float):
        return str(v)
    if not math.isfinite(v):
        return str(v)
    return f"{v:.{digits}g}"


def gamma_cdf(x, shape, rate):
    """Regularized lower incomplete gamma P(shape, rate x) by series / continued fraction."""
    z = rate * x
    if z <= 0:
        return 0.0
    if z < shape + 1:
        term = total = 1.0 / shape
        n = shape
        for _ in range(10000):
            n += 1
            term *= z / n
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return total * math.exp(-z + shape * math.log(z) - math.lgamma(shape))
    # Lentz continued fraction for Q.
    b = z + 1 - shape
    c = 1e300
    d = 1 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - shape)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        delta = d * c
        h *= delta
        if abs(delta - 1) < 1e-15:
            break
    return 1 - math.exp(-z + shape * math.log(z) - math.lgamma(shape)) * h


NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?( ?± ?[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)?$")

# The page (report.html): at a laptop width the tables take the left column and the filling's tall
# figures (Fig 1 and the force network) a narrow right column beside them; the other figures
# follow in a grid, each with its caption under it. Text cells are left-aligned, numbers right.
STYLE = """
body{font-family:sans-serif;margin:0 auto;padding:0 16px;max-width:1240px;line-height:1.35;color:#222}
h1{font-size:1.6em}h2{font-size:1.25em;margin:1.2em 0 .4em}h3{font-size:1.05em}
p{max-width:60em}
.top{display:flex;gap:24px;align-items:flex-start}
.top .tables{flex:1 1 auto;min-width:0}
.top .side{flex:0 0 260px;display:flex;flex-direction:column;gap:16px;position:sticky;top:8px}
.side img{width:100%;max-height:92vh;object-fit:contain}
table{border-collapse:collapse;margin:.3em 0 .8em;max-width:100%}
td,th{border:1px solid #aaa;padding:2px 6px;text-align:left;vertical-align:top;overflow-wrap:anywhere}
th{background:#eef1f5}
td.num,th.num{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}
.figs{display:grid;grid-template-columns:repeat(auto-fill,minmax(360px,1fr));gap:20px}
figure{margin:0;min-width:0}
figure img{width:100%;height:auto;display:block;border:1px solid #ddd}
figcaption{font-size:.9em;color:#444;margin-top:4px}
pre{white-space:pre-wrap;overflow-wrap:anywhere;background:#f6f6f6;padding:6px}
@media (max-width:800px){.top{flex-direction:column}.top .side{flex-basis:auto;position:static;width:260px}}
"""


def numeric_cell(text):
    t = str(text).strip()
    return t in ("-", "nan", "inf", "-inf") or bool(NUMBER.match(t))


class Report:
    """Collects the report as markdown and HTML. HTML parts before figures_here() form the tables
    column; figures placed "side" go beside it, the others into the grid at figures_here()."""

    def __init__(self, out_dir):
        self.dir = out_dir
        self.md = []
        self.html = []      # the flow before figures_here()
        self.after = None   # the flow after it (a list once figures_here() was called)
        self.side = []
        self.grid = []

    def _out(self):
        return self.html if self.after is None else self.after

    def heading(self, text, level=2):
        self.md.append("#" * level + " " + text + "\n")
        self._out().append(f"<h{level}>{html.escape(text)}</h{level}>")

    def para(self, text):
        self.md.append(text + "\n")
        self._out().append(f"<p>{html.escape(text)}</p>")

    def code(self, text):
        self.md.append("```\n" + text + "\n```\n")
        self._out().append(f"<pre>{html.escape(text)}</pre>")

    def table(self, header, rows):
        self.md.append("| " + " | ".join(header) + " |")
        self.md.append("|" + "---|" * len(header))
        for r in rows:
            self.md.append("| " + " | ".join(str(c) for c in r) + " |")
        self.md.append("")
        # A column is numeric when every cell is a number (or "-"): right-aligned, header too.
        num = [bool(rows) and all(numeric_cell(r[i]) for r in rows if i < len(r)) and
               any(str(r[i]).strip() != "-" for r in rows if i < len(r)) for i in range(len(header))]
        cls = lambda i: ' class="num"' if i < len(num) and num[i] else ""
        cells = "".join(f"<th{cls(i)}>{html.escape(h)}</th>" for i, h in enumerate(header))
        body = "".join("<tr>" + "".join(f"<td{cls(i)}>{html.escape(str(c))}</td>" for i, c in enumerate(r)) + "</tr>"
                       for r in rows)
        self._out().append(f"<table><tr>{cells}</tr>{body}</table>")

    def figures_here(self, title="Figures"):
        self.md.append("## " + title + "\n")
        self.figures_title = title
        self.after = []

    def figure(self, name, caption, side=False):
        path = os.path.join(self.dir, name)
        self.md.append(f"![{caption}]({name})\n")
        with open(path, "rb") as f:
            data = base64.b64encode(f.read()).decode()
        (self.side if side else self.grid).append(
            f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def write(self, title):
        md_text = "# " + title + "\n\n" + "\n".join(self.md)
        body = [f"<h1>{html.escape(title)}</h1>",
                '<div class="top"><div class="tables">' + "\n".join(self.html) + "</div>" +
                ('<aside class="side">' + "\n".join(self.side) + "</aside>" if self.side else "") + "</div>"]
        if self.after is not None:
            body.append(f"<h2>{html.escape(self.figures_title)}</h2>")
            if self.grid:
                body.append('<div class="figs">' + "\n".join(self.grid) + "</div>")
            body += self.after
        html_text = (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
                     f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
                     f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>" +
                     "\n".join(body) + "</body></html>\n")
        for name, text in (("report.md", md_text), ("report.html", html_text)):
            tmp = os.path.join(self.dir, name + ".tmp")
            with open(tmp, "w") as f:
                f.write(text)
            os.replace(tmp, os.path.join(self.dir, name))


def save_silo_figure(fig, ax, height, title, path):
    """Axes of the silo cross-section (x / R in [-1.1, 1.1], height / R from -0.1 to height), saved at 130 dpi."""
    import matplotlib.pyplot as plt  # already imported (with the Agg backend) by the callers
    ax.set_xlim(-1.1, 1.1)
    ax.set_ylim(-0.1, height)
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_ylabel("height / R")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def make_figures(d, est, fill):
    """Writes the PNG figures; returns a list of (file, caption)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse
    from matplotlib.collections import LineCollection, PatchCollection

    figs = []
    parts = read_csv(os.path.join(d, "particles.csv"))
    xs, ys = column(parts, "x"), column(parts, "y")
    height = max(ys) + 1 if ys else 1
    # Fig 1: the filling with true shapes.
    fig, ax = plt.subplots(figsize=(4, max(4, 4 * height / 2.2)))
    patches = [Ellipse((float(p["x"]), float(p["y"])), 2 * float(p["a"]), 2 * float(p["b"]),
                       angle=math.degrees(float(p["angle"]))) for p in parts]
    ax.add_collection(PatchCollection(patches, facecolor="#c9d6e8", edgecolor="#334", linewidth=0.3))
    ax.axvline(-1, color="k")
    ax.axvline(1, color="k")
    ax.axhline(0, color="k")
    save_silo_figure(fig, ax, height, f"Fig 1: the filling ({len(parts)} particles)", os.path.join(d, "fig1_filling.png"))
    figs.append(("fig1_filling.png", "Fig 1: the filling, every particle with its shape and orientation (lengths / R)."))

    # Force network.
    forces = read_csv(os.path.join(d, "forces.csv"))
    if forces:
        fmax = max(float(r["force"]) for r in forces) or 1.0
        segs = [((float(r["x1"]), float(r["y1"])), (float(r["x2"]), float(r["y2"]))) for r in forces]
        widths = [3.0 * float(r["force"]) / fmax for r in forces]
        fig, ax = plt.subplots(figsize=(4, max(4, 4 * height / 2.2)))
        ax.add_collection(LineCollection(segs, linewidths=widths, colors="k"))
        save_silo_figure(fig, ax, height, "Force network (line width ~ contact force)", os.path.join(d, "fig_force_network.png"))
        figs.append(("fig_force_network.png", "Force network: contact forces drawn between the touching centres, line width proportional to the force."))

    ma = read_csv(os.path.join(d, "windows.csv"))
    by_h = {}
    for r in ma:
        by_h.setdefault(round(float(r["h"]), 6), []).append(r)
    kK, IK = est.get("kappa_K"), est.get("I_K")

    # Fig 2: empirical distribution functions of K_h against fitted gamma CDFs.
    fig, ax = plt.subplots(figsize=(6, 4))
    for shift, h in zip((0.0, 0.5, 1.0), (0.2, 0.5, 0.8)):
        rows = by_h.get(round(h, 6))
        if not rows:
            continue
        k = sorted(float(r["K"]) for r in rows if math.isfinite(float(r["K"])))
        if not k:
            continue
        n = len(k)
        ax.step([v + shift for v in k], [(i + 1) / n for i in range(n)], where="post", label=f"K_h, h = {h}")
        if kK and IK and kK > 0 and IK > 0:
            shape, rate = h * kK * kK / IK, h * kK / IK
            grid = [k[-1] * 1.3 * i / 200 for i in range(201)]
            ax.plot([g + shift for g in grid], [gamma_cdf(g, shape, rate) for g in grid], "--", color="gray")
    ax.set_xlabel("K_h (h = 0.5 shifted by 0.5, h = 0.8 by 1.0)")
    ax.set_ylabel("distribution function")
    ax.set_title("Fig 2: K_h against the gamma model (dashed)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig2_K_distribution.png"), dpi=130)
    plt.close(fig)
    figs.append(("fig2_K_distribution.png", "Fig 2: empirical distribution functions of K_h for h = 0.2, 0.5, 0.8 against the gamma distribution functions with the estimated kappa_K, I_K."))

    sec = read_csv(os.path.join(d, "section.csv"))
    h05 = read_csv(os.path.join(d, "curves.csv"))
    pred = read_csv(os.path.join(d, "predictions.csv"))
    px = column(pred, "x")

    # Fig 3: S(x) and the moving-average normal wall stress K S (h = 0.5).
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(column(sec, "x"), column(sec, "S"), label="S(x), cross-section average")
    if h05:
        ax.plot(column(h05, "x"), column(h05, "normal"), label="K S, wall normal stress, h = 0.5")
    ax.set_xlabel("depth x / R")
    ax.set_ylabel("stress / (R gamma)")
    ax.set_title("Fig 3: vertical and wall normal stress")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig3_stresses.png"), dpi=130)
    plt.close(fig)
    figs.append(("fig3_stresses.png", "Fig 3: S(x) and the moving-average normal wall stress K S (h = 0.5) against depth."))

    # Figs 4-7: data with the model's mean and mean +- one standard deviation.
    panels = [
        ("fig4_S.png", "Fig 4: S(x)", column(sec, "x"), column(sec, "S"), "S"),
        ("fig5_KS.png", "Fig 5: K S (h = 0.5)", column(h05, "x"), column(h05, "normal"), "KS"),
        ("fig6_K.png", "Fig 6: K(x) (h = 0.5)", column(h05, "x"), column(h05, "K"), "K"),
        ("fig7_mu.png", "Fig 7: mu(x) (h = 0.5)", column(h05, "x"), column(h05, "mu"), "mu"),
    ]
    for name, title, dx, dy, key in panels:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(dx, dy, color="C0", label="filling")
        mx = column(pred, "KS_x") if key == "KS" else px
        mean = column(pred, key + "_mean")
        ax.plot(mx, mean, color="C3", label="model mean")
        if pred and key + "_sd" in pred[0]:
            sd = column(pred, key + "_sd")
            ax.plot(mx, [m + s for m, s in zip(mean, sd)], "--", color="C3", label="mean +- sd")
            ax.plot(mx, [m - s for m, s in zip(mean, sd)], "--", color="C3")
        ax.set_xlabel("depth x / R")
        ax.set_title(title + " with the model from the four estimates")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(d, name), dpi=130)
        plt.close(fig)
        figs.append((name, title + ": the filling's curve with the model's mean and mean +- one standard deviation."))
    return figs


def read_stress_field(d):
    """stress_field.csv as a regular grid: (Xs, xs, {name: 2D list [row x][column X] or None})."""
    rows = read_csv(os.path.join(d, "stress_field.csv"))
    Xs = sorted({float(r["X"]) for r in rows})
    xs = sorted({float(r["x"]) for r in rows})
    ix = {v: i for i, v in enumerate(Xs)}
    iy = {v: i for i, v in enumerate(xs)}
    grid = {k: [[None] * len(Xs) for _ in xs] for k in ("sxx", "syy", "sxy", "K")}
    for r in rows:
        for k in grid:
            grid[k][iy[float(r["x"])]][ix[float(r["X"])]] = float(r[k])
    return Xs, xs, grid


def stress_field_figures(d, height):
    """sigma_yy map, K map and the principal directions over the force network, from stress_field.csv
    (written when the scene says [measure] stress_field = true); returns a list of (file, caption)."""
    if not os.path.exists(os.path.join(d, "stress_field.csv")):
        return []
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    import numpy as np

    Xs, xs, g = read_stress_field(d)
    if len(Xs) < 2 or len(xs) < 2:
        return []
    top = height  # the field's depth x is below the top surface H; plot height = H/R - x
    with open(os.path.join(d, "filling.json")) as f:
        H = json.load(f).get("fill_height_over_R", top)
    X = np.array(Xs)
    Y = H - np.array(xs)
    out = []
    for key, name, title, cmap in (("syy", "fig_field_syy.png", "sigma_yy / (R gamma)", "viridis"),
                                   ("K", "fig_field_K.png", "K = sigma_xx / sigma_yy", "coolwarm")):
        Z = np.array([[np.nan if v is None else v for v in row] for row in g[key]])
        fig, ax = plt.subplots(figsize=(4, max(4, 4 * height / 2.2)))
        if key == "K":
            finite = Z[np.isfinite(Z)]
            lo, hi = (np.percentile(finite, 2), np.percentile(finite, 98)) if finite.size else (0, 1)
            m = ax.pcolormesh(X, Y, Z, shading="nearest", cmap=cmap, vmin=lo, vmax=hi)
        else:
            m = ax.pcolormesh(X, Y, Z, shading="nearest", cmap=cmap)
        fig.colorbar(m, ax=ax, label=title)
        save_silo_figure(fig, ax, height, "Coarse-grained " + title, os.path.join(d, name))
        out.append((name, f"Coarse-grained {title} on the field grid (stress_field.csv; nodes with sigma_yy > 0)."))

    # Principal directions: a bar along the major principal stress at every few nodes, over the force network.
    fig, ax = plt.subplots(figsize=(4, max(4, 4 * height / 2.2)))
    forces = read_csv(os.path.join(d, "forces.csv"))
    if forces:
        fmax = max(float(r["force"]) for r in forces) or 1.0
        ax.add_collection(LineCollection([((float(r["x1"]), float(r["y1"])), (float(r["x2"]), float(r["y2"]))) for r in forces],
                                         linewidths=[2.0 * float(r["force"]) / fmax for r in forces], colors="0.6"))
    step = max(1, int(round(0.2 / max(1e-9, X[1] - X[0]))))
    segs, colors = [], []
    for i in range(0, len(xs), step):
        for j in range(0, len(Xs), step):
            sxx, syy, sxy = g["sxx"][i][j], g["syy"][i][j], g["sxy"][i][j]
            if sxx is None:
                continue
            ang = 0.5 * math.atan2(2 * sxy, sxx - syy)
            ratio = (0.5 * (sxx + syy) - math.hypot(0.5 * (sxx - syy), sxy)) / max(1e-300, 0.5 * (sxx + syy) + math.hypot(0.5 * (sxx - syy), sxy))
            L = 0.08
            cx, cy = Xs[j], H - xs[i]
            segs.append(((cx - L * math.cos(ang), cy - L * math.sin(ang)), (cx + L * math.cos(ang), cy + L * math.sin(ang))))
            colors.append(ratio)
    if segs:
        lc = LineCollection(segs, array=np.array(colors), cmap="plasma", linewidths=1.5)
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="minor / major principal stress")
    save_silo_figure(fig, ax, height, "Major principal stress directions", os.path.join(d, "fig_field_principal.png"))
    out.append(("fig_field_principal.png", "Direction of the major principal stress (bars, coloured by minor/major) over the force network (grey)."))
    return out


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    d = sys.argv[1]
    with open(os.path.join(d, "filling.json")) as f:
        fill = json.load(f)
    with open(os.path.join(d, "estimates.json")) as f:
        est = json.load(f)
    stages = {}
    if os.path.exists(os.path.join(d, "stages.json")):
        with open(os.path.join(d, "stages.json")) as f:
            stages = json.load(f)

    r = Report(d)
    r.heading("Scene and provenance")
    r.table(["item", "value"], [[k, fmt(fill[k])] for k in fill.get("provenance_keys", []) if k in fill])
    overrides = [l for l in fill.get("scene_text", "").splitlines() if "# --set " in l]
    if overrides:
        r.para("Scene keys overridden on the command line (`--set`; the effective scene is in filling.json, `scene_text`):")
        r.code("\n".join(overrides))
    r.heading("The filling")
    r.table(["quantity", "value"], [[label, fmt(fill.get(k))] for k, label in (
        ("particles", "particles"), ("aspect_ratio", "aspect ratio e = a/b"),
        ("half_width_m", "half-width R [m]"), ("fill_height_over_R", "filling height / R"),
        ("packing_fraction", "packing fraction"), ("weight_density", "weight density gamma [N/m^3 per unit thickness]"),
        ("coordination_number", "coordination number"), ("wall_share", "share of weight carried by the walls"),
        ("floor_share", "share of weight carried by the floor"), ("balance_error", "static balance relative error"))
        if k in fill])

    r.heading("Estimates")
    e = fill.get("aspect_ratio")
    paper = None
    if e is not None:
        for pe, vals in PAPER.items():
            if abs(pe - e) < 5e-3:
                paper = dict(zip(("kappa_K", "I_K", "mu_m", "mu_I"), vals))
                paper["kappa"] = paper["kappa_K"] * paper["mu_m"]
                paper["intensity"] = paper["I_K"] * paper["mu_I"] ** 2
                paper["lambda"] = paper["kappa"] / paper["intensity"]
                paper["alpha"] = 1 / (paper["lambda"] * paper["kappa"] * math.log1p(1 / paper["lambda"]))
                # the paper's silo: R = 21 cm, a b = 1 cm^2, so R / sqrt(a b) = 21
                paper["I_K_grain"] = 21 * paper["I_K"]
                paper["intensity_grain"] = 21 * paper["intensity"]
    rows = []
    for k in ("kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda", "I_K_grain", "intensity_grain"):
        value = fmt(est.get(k)) if est.get(k) is not None or k + "_undefined" not in est else "undefined: " + est[k + "_undefined"]
        rows.append([k, value, fmt(est.get(k + "_se")), fmt(paper.get(k)) if paper else "-"])
    jf = est.get("janssen_fit") or {}
    if jf.get("verdict"):
        rows.append(["Janssen fit verdict", f"{jf.get('verdict')} (p = {fmt(jf.get('p_value'))})", "-", "-"])
    r.table(["parameter", "estimate", "standard error", f"paper (e = {e})" if paper else "paper"], rows)
    if not paper:
        r.para("The paper has no Table 2/3 values for this eccentricity (it reports e = 1.21, 2.25, 3.00, 4.00).")
    status = est.get("status") or est.get("termination")
    if status:
        r.para(f"Estimation status: {status}. {est.get('message', '')}")

    plateau = est.get("plateau", {})
    scan = est.get("window_scan")
    if isinstance(scan, list) and scan:
        r.heading("Window scan")
        r.para("Gamma maximum likelihood of the non-overlapping window averages K_h for each window length h: "
               "shape k and rate lambda(h), kappa_K(h) = k/lambda, I_K(h) = h k/lambda^2, and the friction "
               f"intensity ratio mu_I(h). Plateau: h in [{fmt(plateau.get('h_lo'))}, {fmt(plateau.get('h_hi'))}], "
               f"{plateau.get('jackknife_blocks', '?')} jackknife blocks. Zeros are windows without a normal "
               "force, left-censored at the detection limit (docs/estimation.md).")
        cols = [("h", "h"), ("windows", "windows"), ("zeros", "zeros"), ("k", "k"), ("lambda_h", "lambda(h)"),
                ("kappa_K", "kappa_K"), ("kappa_K_se", "se"), ("I_K", "I_K"), ("I_K_se", "se"),
                ("mu_I", "mu_I"), ("mu_I_se", "se")]
        r.table([c[1] for c in cols],
                [[fmt(row.get(k)) if row.get("ok", True) else ("failed" if k == "k" else "-") for k, _ in cols]
                 for row in scan])
    gof = est.get("goodness_of_fit")
    if isinstance(gof, list) and gof:
        r.heading("Goodness of fit of the gamma assumption")
        r.para("Kolmogorov-Smirnov and Anderson-Darling statistics of the fitted gamma law with parametric-bootstrap "
               "p-values, and the Akaike information criterion of the gamma, exponential and lognormal laws.")
        rows = []
        for g in gof:
            aic = {f.get("law"): f.get("aic") for f in g.get("fits", [])}
            rows.append([fmt(g.get("h")), fmt(g.get("n")), fmt(g.get("censored")), fmt(g.get("ks")),
                         fmt(g.get("ks_p_value")), fmt(g.get("ad")), fmt(g.get("ad_p_value")),
                         fmt(aic.get("gamma")), fmt(aic.get("exponential")), fmt(aic.get("lognormal")),
                         fmt(g.get("best_by_aic"))])
        r.table(["h", "n", "zeros", "KS", "p", "AD", "p", "AIC gamma", "AIC exp", "AIC lognormal", "best"], rows)
    jf = est.get("janssen_fit")
    if isinstance(jf, dict) and jf:
        r.heading("Janssen fit")
        r.para(f"Least squares of alpha [1 - exp(-x/alpha)] to S(x) over x in [{fmt(jf.get('x_begin'))}, "
               f"{fmt(jf.get('x_end'))}] ({jf.get('points')} sections): alpha = {fmt(jf.get('alpha'))}, "
               f"residual sd {fmt(jf.get('residual_sd'))}, GSL {jf.get('gsl_status')} ({jf.get('stop_reason')}); "
               f"deterministic Janssen kappa = 1/alpha = {fmt(jf.get('kappa_deterministic'))}.")

    r.figures_here("Figures")
    try:
        figs = make_figures(d, est, fill)
        parts = read_csv(os.path.join(d, "particles.csv"))
        figs += stress_field_figures(d, max(column(parts, "y")) + 1 if parts else 1)
        for name, caption in figs:
            r.figure(name, caption, side=name in ("fig1_filling.png", "fig_force_network.png"))
    except ImportError as exc:
        r.para(f"Figures were not drawn: matplotlib could not be imported ({exc}). Install python3-matplotlib.")

    if stages:
        r.heading("Stage timings")
        r.table(["stage", "status", "seconds"],
                [[s, v.get("status", ""), fmt(v.get("seconds"), 3)] for s, v in stages.get("stages", {}).items()])
        if stages.get("command"):
            r.heading("Reproduce this run", 3)
            r.code(stages["command"])
    r.write(f"Stochastic Janssen pipeline: {fill.get('scene', '?')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
