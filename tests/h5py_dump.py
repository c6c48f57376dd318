#!/usr/bin/python3
"""Reads a bedload run file with h5py, outside our code, and writes all of it as JSON.

    h5py_dump.py RUN.h5 OUT.json

OUT.json holds {"attributes": {object path: {name: value}},
                "datasets": {path: {"shape", "dtype", "data"}}}, data flattened
row-major; NaN becomes null. The C++ tests compare it with what our own reader
reads, value for value. Run it with /usr/bin/python3 (Debian's python3-h5py).
"""
import json
import math
import sys

import h5py
import numpy


def plain(value):
    """A JSON-safe Python value of an HDF5 attribute or dataset element."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, numpy.ndarray):
        return [plain(v) for v in value.reshape(-1)]
    if isinstance(value, (numpy.floating, float)):
        value = float(value)
        return None if math.isnan(value) else value
    if isinstance(value, (numpy.integer, int)):
        return int(value)
    return value


def main():
    path, out_path = sys.argv[1], sys.argv[2]
    attributes, datasets = {}, {}
    with h5py.File(path, "r") as f:
        attributes["/"] = {k: plain(v) for k, v in f.attrs.items()}

        def visit(name, obj):
            attributes["/" + name] = {k: plain(v) for k, v in obj.attrs.items()}
            if isinstance(obj, h5py.Dataset):
                if obj.shape == ():
                    data = plain(obj[()])
                else:
                    data = plain(obj[...])
                datasets["/" + name] = {
                    "shape": list(obj.shape),
                    "dtype": str(obj.dtype),
                    "data": data,
                }

        f.visititems(visit)
    with open(out_path, "w") as out:
        json.dump({"attributes": attributes, "datasets": datasets}, out, allow_nan=False)


if __name__ == "__main__":
    main()
