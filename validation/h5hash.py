#!/usr/bin/python3
"""Print one sha256 line per dataset and attribute of each HDF5 file given (sorted by path),
then a combined hash. Usage: h5hash.py FILE... [--skip-attr NAME ...]"""
import hashlib
import sys

import h5py
import numpy as np

skip = set()
files = []
args = sys.argv[1:]
while args:
    a = args.pop(0)
    if a == "--skip-attr":
        skip.add(args.pop(0))
    else:
        files.append(a)


def h(value):
    if isinstance(value, (bytes, str)):
        b = value.encode() if isinstance(value, str) else value
    else:
        arr = np.asarray(value)
        if arr.dtype.kind == "O":
            b = repr(arr.tolist()).encode()
        else:
            b = str(arr.dtype).encode() + str(arr.shape).encode() + arr.tobytes()
    return hashlib.sha256(b).hexdigest()[:16]


for f in files:
    lines = []
    with h5py.File(f, "r") as fh:
        def attrs(name, obj):
            for k in sorted(obj.attrs):
                if k in skip:
                    continue
                lines.append(f"{name}@{k} {h(obj.attrs[k])}")
        attrs("/", fh)

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                lines.append(f"{name} {h(obj[()])}")
            attrs(name, obj)
        fh.visititems(visit)
    lines.sort()
    for line in lines:
        print(f"{f}: {line}")
    print(f"{f}: ALL {hashlib.sha256(chr(10).join(lines).encode()).hexdigest()[:16]}")
