#!/usr/bin/python3
"""`janssen export` read back (docs/cli.md, "janssen export").

1. The tiny filling (ellipses): the .vtp parsed with xml.etree (points, vertices, lines, the a, b,
   angle point data and the normal force of each line against the filling and the engine's contact
   count), the extended XYZ by its header and rows (count, Properties columns, shape and
   orientation), the LAMMPS dump by its ITEM sections and columns.
2. A disk filling (tests/cli/data/tiny-disks.toml): exported as a LAMMPS dump pair and imported
   back with `janssen import-lammps`; `janssen measure` of both must agree (wall loads, floor load,
   balance, every section stress) to 1e-9 of the weight.

usage: check_export.py JANSSEN TINY_FILLING DISK_SCENE WORKDIR
"""
import math
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def run(*cmd):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(map(str, cmd))} exited {r.returncode}:\n{r.stdout}{r.stderr}")
    return r.stdout


def check(cond, what, failures):
    if not cond:
        failures.append(what)


def data_array(parent, name):
    for a in parent.iter("DataArray"):
        if a.get("Name") == name:
            return np.array(a.text.split(), dtype=float), int(a.get("NumberOfComponents", "1"))
    raise KeyError(name)


def check_vtk(path, p, contacts, failures):
    root = ET.parse(path).getroot()
    check(root.get("type") == "PolyData", "vtp: VTKFile type is PolyData", failures)
    piece = root.find("PolyData/Piece")
    n = len(p["x"])
    npts, nverts, nlines = (int(piece.get(k)) for k in ("NumberOfPoints", "NumberOfVerts", "NumberOfLines"))
    walls = sum(1 for k in contacts if k == 1)
    check(nverts == n, f"vtp: {nverts} vertices, expected {n} particles", failures)
    check(npts == n + walls + 4, f"vtp: {npts} points, expected {n} + {walls} wall contact points + 4 outline corners",
          failures)
    check(nlines == len(contacts) + 3, f"vtp: {nlines} lines, expected {len(contacts)} contacts + 3 outline", failures)
    pts, comps = data_array(piece.find("Points"), "Points")
    pts = pts.reshape(-1, comps)
    check(np.array_equal(pts[:n, 0], p["x"]) and np.array_equal(pts[:n, 1], p["y"]),
          "vtp: particle points differ from /state/particles x, y", failures)
    pd = piece.find("PointData")
    for name in ("a", "b", "angle"):
        v, _ = data_array(pd, name)
        check(len(v) == npts and np.array_equal(v[:n], p[name]), f"vtp: point data {name} differs from the filling",
              failures)
    cd = piece.find("CellData")
    fn, _ = data_array(cd, "normal_force")
    kind, _ = data_array(cd, "kind")
    check(len(fn) == nverts + nlines, f"vtp: normal_force has {len(fn)} values, expected {nverts + nlines} cells",
          failures)
    lines = kind[nverts:]
    check(np.count_nonzero(lines == 1) == len(contacts) - walls and np.count_nonzero(lines == 2) == walls,
          "vtp: line kinds differ from the contact counts", failures)
    # Every contact line carries a finite normal force; the pile's compressive network is mostly positive.
    f = fn[nverts:nverts + len(contacts)]
    check(np.all(np.isfinite(f)) and np.count_nonzero(f > 0) >= 0.9 * len(f),
          "vtp: contact normal forces not finite or not mostly compressive", failures)
    conn, _ = data_array(piece.find("Lines"), "connectivity")
    check(len(conn) == 2 * nlines and conn.max() < npts, "vtp: line connectivity out of range", failures)


def check_xyz(path, p, failures):
    with open(path) as fh:
        lines = fh.read().splitlines()
    n = len(p["x"])
    check(int(lines[0]) == n, f"xyz: header count {lines[0]}, expected {n}", failures)
    check(len(lines) == n + 2, f"xyz: {len(lines)} lines, expected {n} + 2", failures)
    header = lines[1]
    check('pbc="F F F"' in header and "Lattice=" in header, "xyz: no Lattice/pbc in the comment line", failures)
    props = header.split("Properties=")[1].split()[0].split(":")
    cols, names = 0, []
    for k in range(0, len(props), 3):
        names.append(props[k])
        cols += int(props[k + 2])
    check(names[:4] == ["species", "pos", "aspherical_shape", "orientation"],
          f"xyz: Properties start {names[:4]}", failures)
    rows = [ln.split() for ln in lines[2:]]
    check(all(len(r) == cols for r in rows), f"xyz: rows do not all have {cols} columns", failures)
    v = np.array([[float(x) for x in r[1:]] for r in rows])
    check(np.array_equal(v[:, 0], p["x"]) and np.array_equal(v[:, 1], p["y"]), "xyz: positions differ", failures)
    check(np.array_equal(v[:, 3], p["a"]) and np.array_equal(v[:, 4], p["b"]), "xyz: aspherical_shape != (a, b)",
          failures)
    # orientation (0, 0, sin(angle/2), cos(angle/2)): angle recovered to round-off.
    ang = 2 * np.arctan2(v[:, 8], v[:, 9])
    check(np.allclose(ang, p["angle"], atol=1e-12), "xyz: orientation quaternion does not give the angle", failures)


def read_dump(path, section):
    with open(path) as fh:
        lines = fh.read().splitlines()
    check_items = [ln for ln in lines if ln.startswith("ITEM:")]
    n = int(lines[3])
    head = [ln for ln in lines if ln.startswith("ITEM: " + section)][0]
    cols = head.split()[2:]
    start = lines.index(head) + 1
    rows = np.array([[float(x) for x in ln.split()] for ln in lines[start:start + n]])
    return check_items, cols, rows, len(lines) - start


def check_dump(path, p, failures):
    items, cols, rows, nrows = read_dump(path, "ATOMS")
    n = len(p["x"])
    check(items[:3] == ["ITEM: TIMESTEP", "ITEM: NUMBER OF ATOMS", "ITEM: BOX BOUNDS ff ff pp"],
          f"dump: ITEM lines {items[:3]}", failures)
    check(nrows == n and rows.shape == (n, len(cols)), f"dump: {nrows} rows of {rows.shape[1]}, expected {n} of {len(cols)}",
          failures)
    c = {name: rows[:, k] for k, name in enumerate(cols)}
    check(np.array_equal(c["id"], np.arange(1, n + 1)), "dump: ids are not 1..N", failures)
    check(np.array_equal(c["x"], p["x"]) and np.array_equal(c["y"], p["y"]), "dump: positions differ", failures)
    check(np.array_equal(c["shapex"], 2 * p["a"]) and np.array_equal(c["shapey"], 2 * p["b"]),
          "dump: shapex, shapey are not the diameters 2a, 2b", failures)


def profiles(path):
    with h5py.File(path, "r") as f:
        s = dict(f["scalars"].attrs)
        return s, f["sections/sigma_v"][:]


def main():
    exe, tiny, disk_scene, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    failures = []
    with h5py.File(tiny, "r") as f:
        p = {k: f["state/particles/" + k][:] for k in ("x", "y", "a", "b", "angle")}
    out = run(exe, "export", tiny, "--format", "vtk", "--out", f"{work}/tiny.vtp")
    m = re.search(r"(\d+) pair and (\d+) wall contacts", out)
    n_pairs, n_walls = int(m.group(1)), int(m.group(2))
    contacts = [0] * n_pairs + [1] * n_walls
    check_vtk(f"{work}/tiny.vtp", p, contacts, failures)
    run(exe, "export", tiny, "--format", "xyz", "--out", f"{work}/tiny.xyz")
    check_xyz(f"{work}/tiny.xyz", p, failures)
    run(exe, "export", tiny, "--format", "lammps-dump", "--out", f"{work}/tiny.dump", "--pairs", f"{work}/tiny_pairs.dump")
    check_dump(f"{work}/tiny.dump", p, failures)
    _, pcols, prow, _ = read_dump(f"{work}/tiny_pairs.dump", "ENTRIES")
    check(len(prow) == n_pairs and len(pcols) == 7, f"pairs dump: {len(prow)} rows of {len(pcols)}", failures)
    # An existing output is not replaced without --force.
    r = subprocess.run([exe, "export", tiny, "--format", "xyz", "--out", f"{work}/tiny.xyz"], capture_output=True, text=True)
    check(r.returncode != 0 and "--force" in r.stderr, "export replaced an existing file without --force", failures)
    r = subprocess.run([exe, "export", tiny, "--format", "pdb", "--out", f"{work}/x"], capture_output=True, text=True)
    check(r.returncode != 0 and "pdb" in r.stderr and not os.path.exists(f"{work}/x"), "unknown --format accepted",
          failures)

    # Disk round trip: fill, export as LAMMPS dumps, import, measure both.
    run(exe, "fill", "--scene", disk_scene, "--out", f"{work}/disks.h5")
    run(exe, "export", f"{work}/disks.h5", "--format", "lammps-dump", "--out", f"{work}/disks_atoms.dump",
        "--pairs", f"{work}/disks_pairs.dump")
    with h5py.File(f"{work}/disks.h5", "r") as f:
        width = 2 * f["parameters/fill"].attrs["half_width"]
    run(exe, "import-lammps", "--atoms", f"{work}/disks_atoms.dump", "--pairs", f"{work}/disks_pairs.dump",
        "--width", repr(float(width)), "--out", f"{work}/disks_rt.h5")
    run(exe, "measure", f"{work}/disks.h5", "--out", f"{work}/p0.h5")
    run(exe, "measure", f"{work}/disks_rt.h5", "--out", f"{work}/p1.h5")
    (s0, sig0), (s1, sig1) = profiles(f"{work}/p0.h5"), profiles(f"{work}/p1.h5")
    W = s0["total_weight"]
    for k in ("wall_shear_left", "wall_shear_right", "floor_load", "top_height", "total_weight"):
        check(abs(s0[k] - s1[k]) <= 1e-9 * W, f"round trip: {k} {s0[k]} != {s1[k]}", failures)
    check(len(sig0) == len(sig1) and np.max(np.abs(sig0 - sig1)) <= 1e-9 * W / width,
          "round trip: section stresses differ", failures)
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print(f"export read back: tiny ({len(p['x'])} ellipses, {n_pairs} pair + {n_walls} wall contacts) vtp/xyz/dump ok; "
          f"disk round trip through LAMMPS dumps: loads equal to 1e-9 W")
    return 0


if __name__ == "__main__":
    sys.exit(main())
